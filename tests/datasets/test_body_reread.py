"""The loader parses a log's body from the file after its checks: a file swapped in between is
refused, and a real log reads the same through the second read (issue 14: bounded memory)."""

from __future__ import annotations

import os

import pytest

from rplik.datasets._csvread import _Body, read_raw


def test_a_file_changed_after_the_first_read_is_refused(tmp_path):  # type: ignore[no-untyped-def]
    path = tmp_path / "log.csv"
    path.write_text("t_s,q1_rad\n0,1\n1,2\n")
    body = _Body(path, len("t_s,q1_rad\n"), os.stat(path), True, 0)
    with body.open() as fh:
        assert fh.read() == b"0,1\n1,2\n"
    path.write_text("t_s,q1_rad\n0,1\n1,2\n2,3\n")  # another size
    with pytest.raises(ValueError, match="changed while it was being read"):
        body.open()


def test_bom_and_header_block_offsets_are_those_of_the_file(tmp_path):  # type: ignore[no-untyped-def]
    path = tmp_path / "log.csv"
    path.write_bytes(b"\xef\xbb\xbf# robot: A\nt_s,q1_rad\n0,1.5\n1,2.5\n2,3.5\n")
    raw = read_raw(path)
    assert not raw.problems
    assert raw.metadata == {"robot": "A"}
    assert [v.tolist() for v in raw.values] == [[0.0, 1.0, 2.0], [1.5, 2.5, 3.5]]
    assert raw.lines.tolist() == [3, 4, 5]
