"""``rplik motor test`` and ``rplik motor identify``."""

from __future__ import annotations

import json

import pytest

from rplik.cli import main
from rplik.commissioning import read_motor_json, truth_under_convention
from rplik.datasets import save_encoder_log


def test_every_option_of_both_actions_has_help_and_its_default():
    import argparse

    from rplik.cli import build_parser

    (top,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    (sub,) = [a for a in top.choices["motor"]._actions if isinstance(a, argparse._SubParsersAction)]
    assert list(sub.choices) == ["test", "identify"]
    for parser in sub.choices.values():
        fmt = parser._get_formatter()
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, action.dest
            flag = isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction))
            if action.option_strings and not action.required and not flag:
                assert "default" in fmt._expand_help(action), action.dest


def test_a_log_without_a_signal_exits_2_naming_test_and_signal(tmp_path, capsys, imc112):
    df = imc112.logs(seed=0)["dc_injection"]
    bad = df.drop(columns="ic1_A")
    bad.attrs = dict(df.attrs)
    save_encoder_log(bad, tmp_path / "dc_injection.csv")
    code = main(["motor", "identify", str(tmp_path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert "test 'dc_injection'" in err and "'ic1_A'" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_an_empty_folder_and_an_unknown_motor_exit_2(tmp_path, capsys):
    assert main(["motor", "identify", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "no commissioning log" in capsys.readouterr().err
    assert main(["motor", "test", "--motor", "nope", "--out", str(tmp_path / "o")]) == 2
    assert "Imc112M04" in capsys.readouterr().err  # the choices are listed


@pytest.mark.slow
def test_test_then_identify_writes_a_motor_the_drives_accept(tmp_path, capsys):
    logs, out = tmp_path / "logs", tmp_path / "id"
    assert (
        main(["motor", "test", "--motor", "IM_10HP_460V_60Hz", "--out", str(logs), "--seed", "3"])
        == 0
    )
    assert sorted(p.name for p in logs.iterdir()) == [
        "coast_down.csv",
        "dc_injection.csv",
        "no_load.csv",
        "simulated_motor.json",
        "speed_steps.csv",
        "standstill_ac.csv",
    ]
    assert main(["motor", "test", "--motor", "IM_10HP_460V_60Hz", "--out", str(logs)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["motor", "identify", str(logs), "--out", str(out), "--design", "B"]) == 0
    text = capsys.readouterr().out
    assert "simulated" in text and "NEMA design B" in text
    m = read_motor_json(out / "motor.json")
    truth = truth_under_convention(read_motor_json(logs / "simulated_motor.json"), "B")
    data = json.loads((out / "motor.json").read_text())
    for key, value in data["parameters"].items():
        assert value == pytest.approx(truth[key], rel=0.01), key
    assert m.Lls / (m.Lls + m.Llr) == pytest.approx(0.4)
    assert (out / "parameters.csv").read_text().startswith("parameter,value,std,relative_std,tests")
