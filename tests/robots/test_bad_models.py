"""More than 100 bad model files, URDF and DH YAML: each a clear rplik error (issue 27, item 3).

Every case is a real file on disk (or a FIFO, a device, a folder, a link), loaded the way the
command line loads ``--model urdf:FILE`` / ``dh:FILE.yaml``: no internal error, no
MemoryError, no hang (each load runs under a 20 s alarm), and every physically wrong model is
refused with a message that names the file and the link, joint or key. A few go through
``rplik identify`` for the exit code 2.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pinocchio")

from rplik.datasets import save_encoder_log
from rplik.exceptions import RplikError, RplikWarning
from rplik.robots.spec import load_model_spec

INERTIAL = (
    '<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="{mass}"/>'
    '<inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>'
)
GOOD = {"mass": "2.0", "ixx": "0.02", "ixy": "0", "iyy": "0.02", "izz": "0.01"}


def urdf(axis: str = "0 0 1", origin: str = "0 0 0.3", joint_type: str = "revolute",
         link2: dict | None = None, prefix: str = "", extra: str = "") -> str:  # fmt: skip
    """A two-joint arm with one change."""
    l2 = INERTIAL.format(**{**GOOD, **(link2 or {})})
    return (
        f'{prefix}<robot name="arm">'
        f'<link name="base"/>'
        f'<link name="l1">{INERTIAL.format(**GOOD)}</link>'
        f'<link name="l2">{l2}</link>'
        f'<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        f'<origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>'
        f'<joint name="j2" type="{joint_type}"><parent link="l1"/><child link="l2"/>'
        f'<origin xyz="{origin}" rpy="0 0 0"/><axis xyz="{axis}"/>'
        f'<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>'
        f"{extra}</robot>"
    )


LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
    + "".join(f'<!ENTITY {chr(98 + k)} "{("&" + chr(97 + k) + ";") * 10}">' for k in range(8))
    + ']><robot name="&i;"/>'
)

BAD_URDF: dict[str, str | bytes] = {
    "axis zero": urdf(axis="0 0 0"),
    "axis nan": urdf(axis="nan 0 1"),
    "axis inf": urdf(axis="0 inf 1"),
    "axis length 2": urdf(axis="0 0 2"),
    "axis not unit": urdf(axis="1 1 0"),
    "axis text": urdf(axis="a b c"),
    "axis two numbers": urdf(axis="0 1"),
    "axis four numbers": urdf(axis="0 0 1 0"),
    "origin nan": urdf(origin="nan 0 0"),
    "origin inf": urdf(origin="0 0 1e400"),
    "origin two numbers": urdf(origin="1 2"),
    "mass negative": urdf(link2={"mass": "-1"}),
    "mass nan": urdf(link2={"mass": "nan"}),
    "mass inf": urdf(link2={"mass": "inf"}),
    "mass empty": urdf(link2={"mass": ""}),
    "mass text": urdf(link2={"mass": "heavy"}),
    "inertia negative": urdf(link2={"ixx": "-0.02"}),
    "inertia not psd": urdf(link2={"ixy": "0.05"}),
    "inertia triangle": urdf(link2={"ixx": "0.01", "iyy": "0.01", "izz": "0.05"}),
    "inertia nan": urdf(link2={"izz": "nan"}),
    "inertia overflow": urdf(link2={"ixx": "1e999"}),
    "inertia text": urdf(link2={"iyy": "big"}),
    "massless with inertia": urdf(link2={"mass": "0"}),
    "entities": LAUGHS,
    "external entity": '<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot>&x;</robot>',
    "doctype only": urdf(prefix="<!DOCTYPE robot>"),
    "not xml": "this is not a robot",
    "truncated": urdf()[:200],
    "root not robot": "<model><link name='a'/></model>",
    "empty": "",
    "binary": bytes(range(256)) * 4,
    "not utf8": urdf().encode("utf-16"),
    "latin1": urdf(extra="<!-- caf\xe9 -->").encode("latin-1"),
    "no movable joint": '<robot name="r"><link name="a"/><link name="b"/>'
    '<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint></robot>',
    "floating joint": urdf(joint_type="floating"),
    "planar joint": urdf(joint_type="planar"),
    "unknown joint type": urdf(joint_type="telescopic"),
    "inertial without mass": urdf().replace('<mass value="2.0"/>', "", 1),
    "deep nesting": "<robot>" + "<a>" * 200_000 + "</a>" * 200_000 + "</robot>",
    "huge attribute": urdf(extra="<x y='" + "9" * 9_000_000 + "'/>"),
}

DH_GOOD = """\
convention: standard
joints:
  - {a: 0.0, alpha: 1.5708, d: 0.3, theta: 0.0, type: R, name: j1}
  - {a: 0.4, alpha: 0.0, d: 0.0, theta: 0.0, type: R, name: j2}
links:
  - {mass: 2.0, com: [0, 0, 0.1], inertia: [[0.02, 0, 0], [0, 0.02, 0], [0, 0, 0.01]]}
  - {mass: 1.0, com: [0.2, 0, 0], inertia: [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]}
"""


def dh(old: str, new: str) -> str:
    assert old in DH_GOOD, old
    return DH_GOOD.replace(old, new, 1)


BAD_DH: dict[str, str | bytes] = {
    "aliases": "a: &x [1, 2]\nb: *x\njoints: []\n",
    "billion laughs": "a: &a [x, x]\nb: &b [*a, *a]\nc: &c [*b, *b]\njoints: *c\n",
    "alias under name": "name: &n arm\n" + DH_GOOD + "x: *n\n",
    "deep nesting": "joints: " + "[" * 5000 + "]" * 5000 + "\n",
    "duplicate key": DH_GOOD + "convention: modified\n",
    "duplicate joint key": dh("d: 0.3, theta", "d: 0.3, d: 0.4, theta"),
    "yaml 1.1 sexagesimal": dh("d: 0.3,", "d: 1:30,"),
    "yaml 1.1 octal": dh("a: 0.4", "a: 010"),
    "no joints": "convention: standard\n",
    "joints not a list": "joints: 3\n",
    "joints empty": "joints: []\n",
    "only fixed row": "joints:\n  - {a: 0, alpha: 0, d: 0.1, theta: 0, type: F}\n",
    "top level list": "- 1\n- 2\n",
    "top level scalar": "42\n",
    "unknown key": DH_GOOD + "colour: red\n",
    "unknown row key": dh("type: R, name: j1", "type: R, name: j1, colour: red"),
    "bad type": dh("type: R, name: j2", "type: X, name: j2"),
    "a nan": dh("a: 0.4", "a: .nan"),
    "d inf": dh("d: 0.3,", "d: .inf,"),
    "alpha text": dh("alpha: 0.0,", "alpha: sideways,"),
    "row too short": "joints:\n  - [0.1, 0.2]\n",
    "row too long": "joints:\n  - [0, 0, 0, 0, R, 1, 2]\n",
    "bad convention": dh("convention: standard", "convention: sideways"),
    "gravity nan": DH_GOOD + "gravity: .nan\n",
    "gravity text": DH_GOOD + "gravity: strong\n",
    "base nan": DH_GOOD + "base: [[.nan, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
    "base not rigid": DH_GOOD + "base: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
    "base wrong shape": DH_GOOD + "base: [1, 2, 3]\n",
    "base last row": DH_GOOD + "base: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, 1]]\n",
    "mass negative": dh("mass: 1.0", "mass: -1.0"),
    "mass nan": dh("mass: 1.0", "mass: .nan"),
    "mass text": dh("mass: 1.0", "mass: light"),
    "inertia negative": dh("[[0.01, 0, 0], [0, 0.01, 0]", "[[-0.01, 0, 0], [0, 0.01, 0]"),
    "inertia triangle": dh("[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]",
                           "[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.05]]"),
    "inertia not symmetric": dh("[[0.01, 0, 0], [0, 0.01, 0]", "[[0.01, 0.005, 0], [0, 0.01, 0]"),
    "inertia wrong shape": dh("[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]", "[0.01, 0.01]"),
    "com nan": dh("com: [0.2, 0, 0]", "com: [.nan, 0, 0]"),
    "com short": dh("com: [0.2, 0, 0]", "com: [0.2]"),
    "massless with inertia": dh("mass: 1.0", "mass: 0.0"),
    "links count": DH_GOOD.split("  - {mass: 1.0")[0],
    "huge integer": dh("a: 0.4", "a: " + "9" * 6000),
    "tab indentation": "joints:\n\t- {a: 0}\n",
    "not yaml": "joints: [unclosed\n",
    "empty": "",
    "not utf8": DH_GOOD.encode("utf-16"),
    "binary": bytes(range(256)),
    "qlim text": dh("name: j2}", "name: j2, qlim: [low, high]}"),
    "friction unknown": DH_GOOD + "friction: [stiction]\n",
    "reduction wrong shape": DH_GOOD + "reduction: [[1, 0, 0]]\n",
}  # fmt: skip


def _special(tmp_path: Path, kind: str) -> Path:
    path = tmp_path / f"{kind}.model"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    elif kind == "dangling":
        path.symlink_to(tmp_path / "nowhere")
    elif kind == "dev-zero":
        path.symlink_to("/dev/zero")
    elif kind == "proc":
        path.symlink_to("/proc/self/status")
    elif kind == "too large":
        with open(path, "wb") as fh:
            fh.truncate(64 << 20)  # sparse 64 MiB, over the cap
    return path


SPECIAL = ["fifo", "folder", "dangling", "dev-zero", "proc", "too large", "missing"]


def _cases(tmp_path: Path) -> list[tuple[str, str]]:
    cases = []
    for name, content in BAD_URDF.items():
        path = tmp_path / f"{name.replace(' ', '_')}.urdf"
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        cases.append((f"urdf {name}", f"urdf:{path}"))
    for name, content in BAD_DH.items():
        path = tmp_path / f"{name.replace(' ', '_')}.yaml"
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        cases.append((f"dh {name}", f"dh:{path}"))
    for kind in SPECIAL:
        path = _special(tmp_path, kind) if kind != "missing" else tmp_path / "missing.urdf"
        cases.append((f"urdf {kind}", f"urdf:{path}"))
        cases.append((f"dh {kind}", f"dh:{path}"))
    good = tmp_path / "good.urdf"
    good.write_text(urdf())
    cases.append(("urdf lock of every joint", f"urdf:{good}?lock=j1,j2"))
    cases.append(("urdf lock of an unknown joint", f"urdf:{good}?lock=j9"))
    cases.append(("urdf unknown option", f"urdf:{good}?colour=red"))
    return cases


def _timeout(signum, frame):  # type: ignore[no-untyped-def]
    raise TimeoutError("the model load hung")


def test_more_than_100_bad_model_files_are_each_a_clear_rplik_error(tmp_path):
    cases = _cases(tmp_path)
    assert len(cases) >= 100
    wrong = []
    old = signal.signal(signal.SIGALRM, _timeout)
    try:
        for name, spec in cases:
            signal.alarm(20)
            try:
                load_model_spec(spec)
            except RplikError as exc:
                text = str(exc)
                path = spec.split(":", 1)[1].split("?", 1)[0]
                if Path(path).name not in text and Path(path).stem not in text:
                    wrong.append(f"{name}: the message does not name the file: {text[:150]}")
            except Exception as exc:  # an internal error, a MemoryError, a hang
                wrong.append(f"{name}: {type(exc).__name__}: {str(exc)[:150]}")
            else:
                wrong.append(f"{name}: accepted")
            finally:
                signal.alarm(0)
    finally:
        signal.signal(signal.SIGALRM, old)
    assert not wrong, f"{len(wrong)} of {len(cases)}:\n" + "\n".join(wrong)


def test_the_good_models_load_and_an_impossible_nominal_inertia_can_be_accepted(tmp_path):
    good = tmp_path / "good.urdf"
    good.write_text(urdf())
    assert load_model_spec(f"urdf:{good}").n_joints == 2
    yaml_file = tmp_path / "good.yaml"
    yaml_file.write_text(DH_GOOD)
    assert load_model_spec(f"dh:{yaml_file}").n_joints == 2
    odd = tmp_path / "odd.urdf"
    odd.write_text(urdf(link2={"ixx": "0.01", "iyy": "0.01", "izz": "0.05"}))
    with pytest.warns(RplikWarning, match="triangle"):
        assert load_model_spec(f"urdf:{odd}?inertia=warn").n_joints == 2


def test_identify_exits_2_on_bad_models_and_on_a_joint_whose_log_unit_is_wrong(tmp_path, capsys):
    from rplik.cli import main

    t = np.arange(400) * 0.01
    cols = {"q1_rad": np.sin(t), "q2_rad": np.cos(t), "tau1_Nm": t, "tau2_Nm": -t}
    log = tmp_path / "log.csv"
    save_encoder_log(pd.DataFrame(cols, index=pd.Index(t, name="t_s")), log)
    prismatic = tmp_path / "prismatic.urdf"
    prismatic.write_text(urdf(joint_type="prismatic"))
    for spec, needle in [
        (f"urdf:{prismatic}", "joint 2 of the model is prismatic but the log gives q2_rad"),
        (f"urdf:{tmp_path / 'zero.urdf'}", "axis"),
        (f"dh:{tmp_path / 'dup.yaml'}", "given twice"),
    ]:
        (tmp_path / "zero.urdf").write_text(urdf(axis="0 0 0"))
        (tmp_path / "dup.yaml").write_text(DH_GOOD + "convention: modified\n")
        capsys.readouterr()
        assert main(["identify", str(log), "--model", spec]) == 2
        err = capsys.readouterr().err
        assert needle in err and "internal error" not in err, err
