"""Write the hostile / malformed encoder-log corpus into a folder and list what each must give.

``python tests/datasets/corpus/make_corpus.py DIR`` writes every file (plus sidecars, a FIFO and
symlinks) into ``DIR`` and prints the manifest as JSON; :func:`make_corpus` does the same from
Python. Every case must make :func:`rplik.datasets.load_encoder_log` raise an rplik error that is
a ``ValueError`` or an ``OSError``, whose message names the file and holds every string of
``expect`` (the line and column where the defect has one).

The cases are the ones a hostile or careless user produces (issue 14): cell defects in every
kind of column, encoder counts beyond 2⁵³, degenerate resolutions, YAML bombs (aliases, deep
nesting, huge integers), oversized headers, lines and column counts, files that are not regular
files, CR-only line endings, truncation, stale sidecars.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

RES = "# joints: {1: {counts_per_rev: 4096, gear_ratio: 10}}\n"
# Column name -> a valid value, for the cell-defect family (time is column 1).
COLUMNS = {
    "q1_rad": "0.5",
    "qd2_m_s": "0.1",
    "tau1_Nm": "1.5",
    "f2_N": "20",
    "i3_A": "0.3",
    "u3_V": "12",
    "qdd1_rad_s2": "0.0",
}
# Bad cell text -> the words the message must hold.
CELL_DEFECTS = {
    "word": ("abc", "not a number"),
    "empty": ("", "empty cell"),
    "nan": ("nan", "NaN value"),
    "inf": ("-inf", "infinite value"),
    "overflow": ("1e999", "infinite value"),
    "hex": ("0x10", "not a number"),
    "two_signs": ("--1", "not a number"),
}


def _cases() -> list[dict[str, Any]]:
    """Every case as ``{name, data | kind, expect, sidecar?}`` (data as bytes)."""
    cases: list[dict[str, Any]] = []

    def add(name: str, data: bytes | str | None, expect: list[str], **extra: Any) -> None:
        if isinstance(data, str):
            data = data.encode("utf-8")
        cases.append({"name": name, "data": data, "expect": expect, **extra})

    # A. One bad cell on line 3 in each kind of column (and in the time column).
    for col, good in COLUMNS.items():
        for defect, (cell, words) in CELL_DEFECTS.items():
            text = f"t_s,{col}\n0.0,{good}\n0.001,{cell}\n0.002,{good}\n"
            add(f"cell_{defect}_{col}", text, ["line 3", "column 2", words])
    for defect in ("word", "empty", "nan"):
        cell, words = CELL_DEFECTS[defect]
        add(f"cell_{defect}_t_s", f"t_s,q1_rad\n0.0,1\n{cell},2\n", ["line 3", "column 1", words])

    # B. Encoder counts that float64 cannot hold exactly, or that are not counts.
    for name, cell, words in [
        ("counts_1e20", "1e20", "outside ±2⁵³"),
        ("counts_2p53_plus_2", str(2**53 + 2), "outside ±2⁵³"),
        ("counts_minus_1e16", "-1e16", "outside ±2⁵³"),
        ("counts_fraction", "5.5", "whole numbers"),
        ("counts_nan", "nan", "NaN value"),
        ("counts_inf", "inf", "infinite value"),
    ]:
        text = RES + f"t_s,enc1_counts\n0.0,0\n0.001,{cell}\n"
        add(name, text, ["line 4", "column 2", words])

    # C. Resolutions that are not finite positive numbers, or whose products degenerate.
    for name, entry, words in [
        ("cpr_subnormal", "counts_per_rev: 1.0e-320, gear_ratio: 1", "not a finite non-zero"),
        ("cpr_tiny_gear_tiny", "counts_per_rev: 1.0e-200, gear_ratio: 1.0e-200", "not a finite"),
        ("cpr_huge_gear_huge", "counts_per_rev: 1.0e+200, gear_ratio: 1.0e+200", "not a finite"),
        ("cpr_zero", "counts_per_rev: 0, gear_ratio: 1", "must be a positive number"),
        ("cpr_negative", "counts_per_rev: -4096, gear_ratio: 1", "must be a positive number"),
        ("cpr_inf", "counts_per_rev: .inf, gear_ratio: 1", "must be a positive number"),
        ("cpr_nan", "counts_per_rev: .nan, gear_ratio: 1", "must be a positive number"),
        ("cpr_word", "counts_per_rev: fifty, gear_ratio: 1", "must be a number"),
        ("gear_zero", "counts_per_rev: 4096, gear_ratio: 0", "non-zero number"),
        ("lead_negative", "counts_per_rev: 4096, gear_ratio: 1, lead_m: -0.01", "positive"),
        ("cpr_missing", "gear_ratio: 1", "'counts_per_rev' is missing"),
        ("cpr_bool", "counts_per_rev: true, gear_ratio: 1", "must be a number"),
    ]:
        text = f"# joints: {{1: {{{entry}}}}}\nt_s,enc1_counts\n0.0,0\n0.001,5\n"
        add(name, text, ["column 2 ('enc1_counts')", words])
    add(
        "derived_overflow",
        "# joints: {1: {counts_per_rev: 1.0e-300, gear_ratio: 1.0e-7}}\n"
        "t_s,enc1_counts\n0.0,0\n0.001,9000000000000000\n",
        ["line 4", "column 2", "not finite"],
    )

    # D. Hostile or broken YAML in the header block.
    laughs = ["# a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 10):
        prev = f"*a{i - 1}"
        laughs.append(f"# a{i}: &a{i} [{', '.join([prev] * 9)}]")
    add("yaml_billion_laughs", "\n".join(laughs) + "\nt_s,q1_rad\n0,1\n", ["line 1", "aliases"])
    add("yaml_recursive_alias", "# a: &a [*a]\nt_s,q1_rad\n0,1\n", ["line 1", "aliases"])
    add("yaml_anchor_only", "# a: &x 1\n# b: 2\nt_s,q1_rad\n0,1\n", ["line 1", "aliases"])
    add(
        "yaml_deep_nesting",
        "# a: " + "[" * 5000 + "]" * 5000 + "\nt_s,q1_rad\n0,1\n",
        ["line 1", "nest"],  # libyaml's own depth limit, or rplik's
    )
    add(
        "yaml_deep_mappings",
        "# a: " + "{b: " * 3000 + "1" + "}" * 3000 + "\nt_s,q1_rad\n0,1\n",
        ["line 1", "nest"],
    )
    add("yaml_huge_int", "# n: " + "9" * 5000 + "\nt_s,q1_rad\n0,1\n", ["cannot be read"])
    add("yaml_unclosed", "# robot: rpp\n# joints: [1,\nt_s,q1_rad\n0,1\n", ["line ", "YAML"])
    add("yaml_tab_indent", "# a:\n#\tb: 1\nt_s,q1_rad\n0,1\n", ["line 2", "YAML"])
    add("yaml_bad_quote", "# a: 'abc\nt_s,q1_rad\n0,1\n", ["line ", "YAML"])
    add("yaml_list", "# - a\n# - b\nt_s,q1_rad\n0,1\n", ["lines 1-2", "mapping"])
    add("yaml_int_key", "# 1: a\nt_s,q1_rad\n0,1\n", ["keys must be strings"])
    add("yaml_joint_word", "# joints: {x: {gear_ratio: 1}}\nt_s,q1_rad\n0,1\n", ["joint numbers"])
    add(
        "yaml_python_tag",
        "# a: !!python/object/apply:os.system [ls]\nt_s,q1_rad\n0,1\n",
        ["line 1"],
    )
    add(
        "yaml_10MB_comment",
        "#" + "x" * (10 << 20) + "\nt_s,q1_rad\n0,1\n",
        ["line 1", "max_line_bytes"],
    )
    add(
        "yaml_2MB_block",
        "".join(f"# k{i}: {'v' * 200}\n" for i in range(10_000)) + "t_s,q1_rad\n0,1\n",
        ["max_header_bytes"],
    )
    add("header_not_utf8", b"# robot: \xff\xfe\nt_s,q1_rad\n0,1\n", ["line 1", "not UTF-8"])
    add("reserved_key", "# rplik: 1\nt_s,q1_rad\n0,1\n", ["'rplik' is reserved"])

    # E. Hostile sidecars.
    plain = "t_s,q1_rad\n0,1\n"
    for name, suffix, text, words in [
        ("side_laughs", ".meta.yaml", "\n".join(x[2:] for x in laughs) + "\n", "aliases"),
        ("side_recursive", ".meta.yaml", "a: &a [*a]\n", "aliases"),
        ("side_deep_json", ".meta.json", "[" * 100_000 + "]" * 100_000, "JSON"),
        ("side_huge_int_json", ".meta.json", '{"n": ' + "9" * 5000 + "}", "JSON"),
        ("side_huge_int_yaml", ".meta.yaml", "n: " + "9" * 5000 + "\n", "cannot be read"),
        ("side_bad_json", ".meta.json", '{"a": 1,}', "line 1, column 9"),
        ("side_list", ".meta.yaml", "- 1\n- 2\n", "must hold a mapping"),
        ("side_big", ".meta.yaml", "a: " + "x" * (2 << 20) + "\n", "larger than"),
        ("side_not_utf8", ".meta.yaml", None, "cannot read sidecar"),
        ("side_conflict", ".meta.yaml", "robot: scara\n", "conflicting metadata"),
    ]:
        body = ("# robot: rpp\n" + plain) if name == "side_conflict" else plain
        side = b"a: \xff\n" if text is None else text.encode("utf-8")
        add(name, body, [words], sidecar=(suffix, side))
    add(
        "two_sidecars",
        plain,
        ["several sidecar files"],
        sidecar=(".meta.yaml", b"a: 1\n"),
        sidecar2=(".meta.json", b'{"a": 1}'),
    )

    # F. Not regular files.
    add("fifo", None, ["named pipe"], kind="fifo")
    add("link_dev_zero", None, ["a device"], kind="link", target="/dev/zero")
    add("link_dev_null", None, ["a device"], kind="link", target="/dev/null")
    add("dangling_link", None, ["cannot read"], kind="link", target="/nonexistent/rplik/x")
    add("folder", None, ["a folder"], kind="dir")

    # G. Structure, line endings, caps, truncation, the first line rplik writes.
    add("cr_only", "t_s,q1_rad\r0,1\r0.1,2\r", ["line 1", "CR only"])
    add(
        "columns_1e6",  # 12 MB: the line-length cap refuses it before the columns are split
        "t_s," + ",".join(f"q{i}_rad" for i in range(1, 10**6)) + "\n0\n",
        ["line 1", "longer than the limit"],
    )
    add("columns_100k_short", "t_s" + ",q1_rad" * 100_000 + "\n0\n", ["line 1", "max_columns"])
    add("columns_5000", "t_s," + ",".join(["q1_rad"] * 5000) + "\n", ["line 1", "max_columns"])
    add("line_2MB", "t_s,q1_rad\n0," + "1" * (2 << 20) + "\n", ["line 2", "max_line_bytes"])
    add("header_stray_cr", "t_s,q1\r_rad,q2_m\n0,1,2\n", ["line 1"])
    add("unterminated_quote", 't_s,q1_rad\n0,"1\n0.1,2\n', ["line 2", "column 2"])
    add("quote_in_header", 't_s,"q1_rad\n0,1\n', ["line 1"])
    add("nul_bytes", b"t_s,q1_rad\n0,1\x00\n0.1,2\n", ["line 2", "column 2", "not a number"])
    add("utf16", "t_s,q1_rad\n0,1\n".encode("utf-16"), ["line 1", "not UTF-8"])
    add("bom_garbage", b"\xef\xbb\xbf\xff\xfe,q1_rad\n0,1\n", ["line 1", "not UTF-8"])
    add("truncated", "t_s,q1_rad,q2_m\n0,1,2\n0.001,1", ["line 3", "truncated last line"])
    add("too_many_fields", "t_s,q1_rad\n0,1\n0.1,2,3\n", ["line 3", "expected 2 fields"])
    add("blank_inside", "t_s,q1_rad\n0,1\n\n0.2,3\n", ["line 3", "blank line"])
    add("blank_first", "\nt_s,q1_rad\n0,1\n", ["line 1", "blank"])
    add("time_backwards", "t_s,q1_rad\n0,0\n0.2,0\n0.1,0\n", ["line 4", "column 1", "strictly"])
    add("time_repeated", "t_s,q1_rad\n0,0\n0.1,0\n0.1,1\n", ["line 4", "column 1", "duplicate"])
    add("no_time", "q1_rad\n0\n", ["line 1", "missing column 't_s'"])
    add("dup_column", "t_s,q1_rad,q1_rad\n0,1,2\n", ["line 1", "column 3", "duplicated"])
    add("unknown_unit", "t_s,q1_deg\n0,0\n", ["line 1", "column 2", "unknown unit"])
    add("empty", "", ["the file is empty"])
    add("only_header", "t_s,q1_rad\n", ["line 1", "no data rows"])
    add("only_metadata", "# robot: rpp\n", ["line 2", "no column header"])
    add(
        "directive_rows_more",
        "#@rplik-log v1 rows=5\nt_s,q1_rad\n0,1\n0.1,2\n",
        ["line 1", "records 5 data rows but the file holds 2"],
    )
    add(
        "directive_rows_fewer",
        "#@rplik-log v1 rows=1\nt_s,q1_rad\n0,1\n0.1,2\n",
        ["line 1", "records 1 data rows but the file holds 2"],
    )
    add("directive_malformed", "#@rplik-log v9 rows=x\nt_s,q1_rad\n0,1\n", ["line 1", "malformed"])
    add(
        "directive_sidecar_missing",
        "#@rplik-log v1 rows=1 sidecar=yaml:" + "0" * 64 + "\nt_s,q1_rad\n0,1\n",
        ["line 1", "is missing"],
    )
    add(
        "directive_sidecar_stale",
        "#@rplik-log v1 rows=1 sidecar=yaml:" + "0" * 64 + "\nt_s,q1_rad\n0,1\n",
        ["line 1", "stale or edited sidecar"],
        sidecar=(".meta.yaml", b"robot: A\n"),
    )
    return cases


def make_corpus(folder: str | Path) -> list[dict[str, Any]]:
    """Write every case into ``folder``; return the manifest (``name``, ``path``, ``expect``)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    manifest = []
    for case in _cases():
        path = folder / f"{case['name']}.csv"
        kind = case.get("kind")
        if kind == "fifo":
            os.mkfifo(path)
        elif kind == "link":
            os.symlink(case["target"], path)
        elif kind == "dir":
            path.mkdir()
        else:
            path.write_bytes(case["data"])
        for key in ("sidecar", "sidecar2"):
            if key in case:
                suffix, data = case[key]
                (folder / f"{case['name']}{suffix}").write_bytes(data)
        manifest.append({"name": case["name"], "path": str(path), "expect": case["expect"]})
    return manifest


if __name__ == "__main__":
    json.dump(make_corpus(sys.argv[1]), sys.stdout, indent=1)
    sys.stdout.write("\n")
