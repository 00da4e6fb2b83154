"""The leakage split: the terminals cannot tell it, and the convention's map is exact."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.commissioning import LEAKAGE_SPLITS, inverse_gamma, leakage_share, t_circuit
from rplik.drives import equivalent_circuit, list_motors, load_motor
from rplik.exceptions import ParameterError

MOTORS = [load_motor(n) for n in list_motors()]


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(MOTORS), st.floats(0.05, 0.95))
def test_the_convention_inverts_the_terminal_parameters(m, share):
    """A record re-split to any share has the same terminal parameters, and splitting those
    back by the record's own share gives the record."""
    g = inverse_gamma(m)
    tc = t_circuit(g["Ls"], g["Lsigma"], g["Rr_referred"], share)
    assert tc["Lls"] / (tc["Lls"] + tc["Llr"]) == pytest.approx(share, rel=1e-10)
    other = dataclasses.replace(m, Lls=tc["Lls"], Llr=tc["Llr"], Lm=tc["Lm"], Rr=tc["Rr"])
    g2 = inverse_gamma(other)
    for key in ("Ls", "Lsigma", "Rr_referred", "Tr"):
        assert g2[key] == pytest.approx(g[key], rel=1e-10)
    own = m.Lls / (m.Lls + m.Llr)
    back = t_circuit(g2["Ls"], g2["Lsigma"], g2["Rr_referred"], own)
    assert back["Lm"] == pytest.approx(m.Lm, rel=1e-9)
    assert back["Rr"] == pytest.approx(m.Rr, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(MOTORS), st.floats(0.1, 0.9), st.floats(1e-3, 1.0))
def test_every_split_has_the_same_equivalent_circuit(m, share, slip):
    """The reason a convention is needed: the stator sees no difference."""
    g = inverse_gamma(m)
    tc = t_circuit(g["Ls"], g["Lsigma"], g["Rr_referred"], share)
    other = dataclasses.replace(m, Lls=tc["Lls"], Llr=tc["Llr"], Lm=tc["Lm"], Rr=tc["Rr"])
    a, b = equivalent_circuit(m, slip), equivalent_circuit(other, slip)
    for key in ("T_e", "I_s_rms", "P_in", "power_factor"):
        assert b[key] == pytest.approx(a[key], rel=1e-9)


def test_design_classes_and_bad_shares():
    assert LEAKAGE_SPLITS == {"A": 0.5, "B": 0.4, "C": 0.3, "D": 0.5, "wound": 0.5}
    assert [leakage_share(k) for k in "ABCD"] == [0.5, 0.4, 0.3, 0.5]
    for bad in (0.0, 1.0, 1.5, "E"):
        with pytest.raises(ParameterError):
            leakage_share(bad)
    with pytest.raises(ParameterError, match="Lsigma < Ls"):
        t_circuit(0.1, 0.2, 1.0, 0.5)


def test_the_presets_split_their_leakage_evenly():
    for m in MOTORS:
        if m.rated is None:
            assert m.Lls == pytest.approx(m.Llr, rel=1e-12)
    assert np.isclose(MOTORS[0].Lls, MOTORS[0].Llr)
