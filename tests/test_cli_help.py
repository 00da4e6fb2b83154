"""Every option of every ``rplik`` subcommand explains itself in ``--help``."""

from __future__ import annotations

import argparse

import pytest

from rplik.cli import SUBCOMMANDS, build_parser


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


def test_every_subcommand_is_registered() -> None:
    assert list(_subparsers()) == list(SUBCOMMANDS)


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_option_has_help_and_its_default(name: str) -> None:
    parser = _subparsers()[name]
    formatter = parser._get_formatter()
    problems = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        label = "/".join(action.option_strings) or action.dest
        if not action.help or not action.help.strip():
            problems.append(f"{label}: no help")
            continue
        if (
            not action.option_strings
            or action.required
            or isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction))
        ):
            continue  # positionals and required options have no default; a flag's is off
        shown = formatter._expand_help(action)
        if "default" not in shown:
            problems.append(f"{label}: its help does not say its default ({shown!r})")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_help_renders(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args([name, "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert "default" in text and f"rplik {name}" in text


def test_shown_defaults_are_the_parsers_defaults() -> None:
    text = _subparsers()["reproduce"].format_help()
    assert "(default: results)" in text and "(default: paper)" in text
    text = _subparsers()["simulate"].format_help()
    assert "(default: ff+pd)" in text and "(default: 8192)" in text
    text = _subparsers()["identify"].format_help()
    assert "(default: 100000000.0)" in text and "(default: joint)" in text
