"""The hostile corpus (issue 14): every file is refused clearly, fast and in little memory.

``corpus/make_corpus.py`` writes the files (more than 100: cell defects in every kind of
column, counts beyond 2⁵³, degenerate resolutions, YAML bombs, oversized headers and lines,
FIFOs and device symlinks, CR-only endings, truncation, stale sidecars). ``corpus/run_limited.py``
loads each in a forked child under ``RLIMIT_CPU`` = 2 s and ``RLIMIT_AS`` = the parent's address
space + 500 MB: a case that needs more is killed by the kernel and fails here. No wall-clock time
is asserted (a child blocked for 60 s without using CPU is reported as hung).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

#: ~130 forked children (12 s of CPU): in the full suite, not the fast loop.
pytestmark = pytest.mark.slow

HERE = Path(__file__).parent / "corpus"


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("corpus")
    proc = subprocess.run(
        [sys.executable, str(HERE / "run_limited.py"), str(folder / "files"), "2", "500"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def test_the_corpus_has_at_least_100_files(results):
    assert len(results["cases"]) >= 100
    assert len({c["name"] for c in results["cases"]}) == len(results["cases"])


def test_every_file_is_refused_with_a_located_rplik_error_within_the_limits(results):
    failures = []
    for case in results["cases"]:
        r = case["result"]
        if r["end"] != "raised":
            failures.append(f"{case['name']}: {r}")
            continue
        message = r["message"]
        problems = []
        if not (r["rplik"] and r["value_or_os"]):
            problems.append(f"raised {r['type']}, not an rplik ValueError/OSError")
        if case["path"] not in message:
            problems.append("the message does not name the file")
        problems += [f"no {e!r} in the message" for e in case["expect"] if e not in message]
        if "Traceback" in message or "pyarrow" in message or 'File "' in message:
            problems.append("a traceback or library internals in the message")
        if problems:
            failures.append(f"{case['name']}: {'; '.join(problems)}\n    {message[:300]!r}")
    assert not failures, "\n".join(failures)
