"""Every command of README.md and of the how-to guides runs, as written, on the shipped data.

The commands are parsed out of the Markdown (lines of ```bash blocks), so that the documents
cannot drift from the code: each ``rplik ...`` / ``python -m rplik ...`` runs in a temporary
folder shared by one document's commands (a later command reads what an earlier one wrote);
a ``reproduce`` or ``simulate`` command that several documents show runs once per session.
Installation and test lines are not run here (CI runs them); they are checked against what
``.ci/run`` and ``pyproject.toml`` provide (an ``apt-get install`` against the one in ``.ci/run``).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import run_once

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [
    ROOT / "README.md",
    ROOT / "docs/getting-started.md",
    *sorted((ROOT / "docs/howto").glob("*.md")),
]
FENCE = re.compile(r"^```bash\n(.*?)^```", re.S | re.M)
#: A ```text block holds lines a command of the same document prints (its numbers included).
OUTPUT = re.compile(r"^```text\n(.*?)^```", re.S | re.M)
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def output_blocks(path: Path) -> list[list[str]]:
    """The non-blank lines of each ```text block of the document."""
    return [
        [line for line in block.splitlines() if line.strip()]
        for block in OUTPUT.findall(path.read_text(encoding="utf-8"))
    ]


def same_line(shown: str, printed: str) -> bool:
    """Equal words, and equal numbers up to the last digit shown (rounding, another BLAS)."""
    a, b = shown.split(), printed.split()
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        if NUMBER.match(x) and NUMBER.match(y):
            digits = len(x.split(".")[1].split("e")[0]) if "." in x else 0
            if abs(float(x) - float(y)) > max(1.5 * 10.0**-digits, 1e-4 * abs(float(x))):
                return False
        elif x != y:
            return False
    return True


def shows_output_of(block: list[str], stdout: str) -> bool:
    """Every line of ``block`` is a line of ``stdout``, in the same order."""
    printed = stdout.splitlines()
    i = 0
    for line in block:
        while i < len(printed) and not same_line(line, printed[i]):
            i += 1
        if i == len(printed):
            return False
        i += 1
    return True


def bash_lines(path: Path) -> list[list[str]]:
    """Each command of the document's ```bash blocks, split on ``&&``, comments removed."""
    commands = []
    for block in FENCE.findall(path.read_text(encoding="utf-8")):
        for line in block.splitlines():
            words = shlex.split(line, comments=True)
            command: list[str] = []
            for word in [*words, "&&"]:
                if word == "&&":
                    if command:
                        commands.append(command)
                    command = []
                else:
                    command.append(word)
    return commands


def is_rplik(command: list[str]) -> bool:
    return command[0] == "rplik" or command[:3] == ["python", "-m", "rplik"]


def rplik_commands(path: Path) -> list[list[str]]:
    return [c for c in bash_lines(path) if is_rplik(c)]


def _without_out(command: list[str]) -> tuple[str, ...]:
    """The command's words after ``rplik``, without its ``--out`` folder."""
    words = list(command[1:] if command[0] == "rplik" else command[3:])
    if "--out" in words:
        i = words.index("--out")
        del words[i : i + 2]
    return tuple(words)


def test_the_documents_have_commands() -> None:
    assert len(rplik_commands(ROOT / "README.md")) >= 5
    assert rplik_commands(ROOT / "docs/howto/identify-a-log.md")
    assert output_blocks(ROOT / "README.md")  # the identify example shows its numbers


def test_an_output_line_matches_up_to_its_digits() -> None:
    line = "FV2        N s/m             19.9984      0.01233     0.0617"
    assert same_line(line, "FV2 N s/m 19.99841 0.01233 0.0617")
    assert not same_line(line, "FV2 N s/m 19.9884 0.01233 0.0617")
    assert not same_line(line, "FV3 N s/m 19.9984 0.01233 0.0617")
    assert shows_output_of(["a 1.0", "c 3"], "a 1.0\nb 2\nc 3\n")
    assert not shows_output_of(["c 3", "a 1.0"], "a 1.0\nb 2\nc 3\n")


def test_install_and_test_lines_are_what_ci_and_pyproject_support() -> None:
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    extras = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    )
    ci = (ROOT / ".ci/run").read_text()
    for path in DOCUMENTS:
        for command in bash_lines(path):
            if is_rplik(command):
                continue
            text = " ".join(command)
            if "pip" in command and "install" in command:
                target = command[-1]
                match = re.fullmatch(r"\.(?:\[([\w,]+)\])?", target)
                assert match, f"{path.name}: installs {target!r}, not this checkout"
                for extra in (match.group(1) or "").split(","):
                    assert not extra or extra in extras, f"{path.name}: no extra {extra!r}"
            elif [w for w in command if w != "sudo"][:2] == ["apt-get", "install"]:
                # a Debian package a document asks for is one that .ci/run installs too
                for package in command[command.index("install") + 1 :]:
                    if not package.startswith("-"):
                        assert re.search(rf"apt-get install [^\n]*\b{package}\b", ci), text
            elif command[:3] == ["python", "-m", "pytest"]:
                for arg in command[3:]:
                    assert arg.startswith("-") or arg.isdigit() or (ROOT / arg).exists(), text
            elif command[:3] in (["python", "-m", "build"], ["python", "-m", "twine"]):
                assert (ROOT / "tests/test_release.py").is_file(), text  # it builds and checks
            elif ".ci/run" in command[:2]:  # [VAR=value] .ci/run [--option]
                env_vars = [w.split("=")[0] for w in command[: command.index(".ci/run")]]
                options = [w for w in command if w.startswith("--")]
                assert all(w in ci for w in env_vars + options), text
            elif command[:3] == ["python", "-m", "sphinx"] or command[0].startswith("RPLIK_DOCS"):
                assert (ROOT / "docs/conf.py").exists() and "-m sphinx -W" in ci
            elif command[0] in ("python3", ".", "python") and (
                "venv" in command or command[0] == "." or command[1].endswith(".py")
            ):
                if command[0] == "python" and command[1].endswith(".py"):
                    assert (ROOT / command[1]).is_file(), text
            else:
                pytest.fail(f"{path.name}: a command neither run nor checked: {text}")
    # the README's test command is the one CI runs
    readme = [" ".join(c) for c in bash_lines(ROOT / "README.md")]
    assert "python -m pytest -n 2" in readme and "python -m pytest -n 2" in ci


#: Commands whose output is a function of their words alone: the README and the guides show some
#: of the same ones (the full ``rplik reproduce`` three times, ``--quick`` three times, like the
#: session's ``reproduce_quick``), and each runs once per session (conftest.run_once), in any
#: xdist worker; its output is copied to where the document's next command reads it.
SHARED = ("reproduce", "simulate")


def _run(command: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    args = command[1:] if command[0] == "rplik" else command[3:]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    return subprocess.run(
        [sys.executable, "-m", "rplik", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )


def _shared(command: list[str], cwd: Path, factory: pytest.TempPathFactory) -> tuple[int, str, str]:
    """Run a SHARED command once per session; put its output at the document's ``--out``."""
    words = list(_without_out(command))
    out = command[command.index("--out") + 1] if "--out" in command else None
    run = run_once(factory, words, Path(out).suffix if out else "")
    if run.returncode == 0 and out is not None:
        target = cwd / out
        target.parent.mkdir(parents=True, exist_ok=True)
        if run.output.is_dir():
            shutil.copytree(run.output, target, dirs_exist_ok=True)
        else:
            shutil.copy2(run.output, target)
    return run.returncode, run.stdout, run.stderr


@pytest.mark.slow
@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_rplik_command_runs(
    path: Path, tmp_path: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    commands = rplik_commands(path)
    if not commands:
        pytest.skip(f"{path.name} has no rplik command")
    printed: list[str] = []
    for command in commands:
        key = _without_out(command)
        reproduce = key[:1] == ("reproduce",)
        if key[:1] in [(name,) for name in SHARED] and "--out" in command:
            returncode, stdout, stderr = _shared(command, tmp_path, tmp_path_factory)
        else:
            proc = _run(command, tmp_path)
            returncode, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
        assert returncode == 0, f"{' '.join(command)}\n{stdout}\n{stderr}"
        printed.append(stdout)
        out = tmp_path / (command[command.index("--out") + 1] if "--out" in command else "results")
        if "--out" in command or reproduce:
            assert out.exists(), f"{' '.join(command)} wrote nothing to {out}"
        if reproduce:
            assert "wall, whole command" in stdout
            assert (out / "report.md").is_file()
            assert len(list((out / "figures").glob("*.png"))) >= 33
        if key[:1] == ("identify",):
            assert "relative effort error" in stdout
    for block in output_blocks(path):  # every number the document shows, as the code prints it
        assert any(shows_output_of(block, out) for out in printed), (
            f"{path.name}: no command prints these lines:\n" + "\n".join(block)
        )
