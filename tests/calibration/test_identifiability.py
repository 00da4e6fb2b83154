"""Identifiable parameters: counts from the literature, reasons, errors on bad requests."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.calibration import (
    CalibrationModel,
    Measurements,
    check_pose_set,
    identifiable_parameters,
    random_configurations,
    simulate_measurements,
)
from rplik.calibration.identifiability import pivoted_selection, resolve_unknowns
from rplik.exceptions import DataFormatError, ParameterError
from rplik.robots import SerialManipulator
from rplik.robots.tables import ur10e_dh
from tests.calibration.conftest import structural


def test_counts_match_the_minimal_parameter_count(ur10, panda, rpp, tiago) -> None:  # type: ignore[no-untyped-def]
    """Everett and Hollerbach's N = 4R + 2P + 6 with full poses (each revolute 4, prismatic 2,
    the base and tool frames 6); position only of one point off the last axis: 3 fewer."""
    assert len(structural(CalibrationModel(ur10), ur10, "pose").kept) == 4 * 6 + 6
    assert len(structural(CalibrationModel(panda), panda, "pose").kept) == 4 * 7 + 6
    assert len(structural(CalibrationModel(tiago), tiago, "pose").kept) == 4 * 7 + 2 + 6
    # a DH table cannot tilt parallel axes (the UR's joints 2-4): two fewer
    ur10e = SerialManipulator.from_dh(ur10e_dh())
    assert len(structural(CalibrationModel(ur10e), ur10e, "pose").kept) == 4 * 6 + 6 - 2
    assert len(structural(CalibrationModel(ur10e, convention="origin"), ur10e, "pose").kept) == 30
    off_axis = CalibrationModel(ur10, markers=np.array([[0.05, 0.0, 0.03]]))
    assert len(structural(off_axis, ur10, "position").kept) == 4 * 6 + 3
    # UR10's tool0 lies on the wrist-3 axis: that joint's offset and one tilt are unseen
    on_axis = structural(CalibrationModel(ur10), ur10, "position")
    assert len(on_axis.kept) == 4 * 6 + 3 - 2
    assert "wrist_3_joint.offset" in on_axis.dropped


def test_each_dropped_parameter_says_why(ur10, rpp) -> None:  # type: ignore[no-untyped-def]
    ident = structural(CalibrationModel(ur10), ur10, "pose")
    assert ident.tolerance == 1e-8
    assert ident.dropped["tool.ry"] == "confounded: tool.ry = 1 * wrist_3_joint.offset"
    assert ident.dropped["shoulder_pan_joint.z"] == "confounded: shoulder_pan_joint.z = 1 * base.z"
    assert ident.combinations["base.rz"] == {"shoulder_pan_joint.offset": pytest.approx(1.0)}
    assert ident.dropped["shoulder_pan_joint.rz"].startswith("confounded")  # an exact copy
    assert "shoulder_pan_joint.offset" in ident.kept  # offsets go first
    assert set(ident.kept).isdisjoint(ident.dropped)
    assert len(ident.kept) + len(ident.dropped) == 6 * 7 + 12
    # the RPP's last row turns about the axis through the point seen: no effect at all
    rpp_ident = structural(CalibrationModel(rpp), rpp, "position")
    assert rpp_ident.dropped["d3.theta"].startswith("no effect on these measurements")
    text = str(ident)
    assert text.splitlines()[0].startswith("kept (30, |R_kk| > 1e-08")


def test_orientation_of_a_single_point_is_not_seen(ur10) -> None:  # type: ignore[no-untyped-def]
    ident = structural(CalibrationModel(ur10), ur10, "position", ["base", "tool"])
    assert ident.dropped["tool.rx"].startswith("no effect")
    assert {"tool.x", "tool.y", "tool.z"} <= set(ident.kept)


def test_an_unobservable_parameter_asked_for_by_name_is_refused(ur10) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    with pytest.raises(ParameterError, match=r"'tool\.ry' was asked for.*wrist_3_joint\.offset"):
        structural(model, ur10, "pose", ["base", "wrist_3_joint.offset", "tool.ry"])
    with pytest.raises(ParameterError, match=r"'tool\.rx' was asked for.*no effect"):
        structural(model, ur10, "position", ["tool.rx", "base"])
    with pytest.raises(ParameterError, match="The unknown 'elbow' names no parameter"):
        resolve_unknowns(model, ["elbow"])
    # a name given one by one wins its tie against a group
    ident = structural(
        model,
        ur10,
        "pose",
        ["offsets", "base", "tool.x", "tool.y", "tool.z", "tool.rx", "tool.rz", "tool.ry"],
    )
    assert "tool.ry" in ident.kept and "wrist_3_joint.offset" in ident.dropped


def test_a_degenerate_pose_set_names_the_file_the_parameters_and_the_column(ur10) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    q = random_configurations(ur10, 30, seed=1)
    q[:, 4] = 0.5  # wrist 2 never moves
    meas = simulate_measurements(model, np.zeros(len(model.names)), q, "pose")
    meas = Measurements(
        meas.q,
        meas.joint_names,
        positions=meas.positions,
        rotations=meas.rotations,
        source="poses.csv",
    )
    ident = identifiable_parameters(model, meas)
    with pytest.raises(DataFormatError) as err:
        check_pose_set(model, meas, ident)
    text = str(err.value)
    assert text.startswith("poses.csv: these 30 poses do not determine")
    assert "wrist_2_joint (always 0.5)" in text
    few = meas.subset(np.arange(4))
    with pytest.raises(DataFormatError, match="4 poses give 24 residuals, fewer than the 30"):
        check_pose_set(model, few, ident)


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(4, 12),
    rank=st.integers(1, 6),
    seed=st.integers(0, 1_000),
    groups=st.lists(st.integers(0, 3), min_size=12, max_size=12),
)
def test_pivoted_selection_finds_the_rank(n, rank, seed, groups) -> None:  # type: ignore[no-untyped-def]
    """The group-ordered pivoting keeps exactly rank(J) independent columns, whatever the
    group order, and each left column is in the span of the kept ones."""
    rng = np.random.default_rng(seed)
    r = min(rank, n)
    J = rng.normal(size=(20, r)) @ rng.normal(size=(r, n)) * rng.uniform(0.01, 100, n)
    kept, ratios, left, zero = pivoted_selection(J, list(range(n)), groups[:n], 1e-8)
    assert zero == set()
    assert len(kept) == np.linalg.matrix_rank(J) == r
    assert all(v > 1e-8 for v in ratios.values())
    if left:
        coef, *_ = np.linalg.lstsq(J[:, kept], J[:, sorted(left)], rcond=None)
        np.testing.assert_allclose(
            J[:, kept] @ coef, J[:, sorted(left)], atol=1e-8 * np.abs(J).max()
        )
    # the lowest group present among independent columns is taken first
    assert groups[kept[0]] == min(groups[i] for i in range(n) if np.any(J[:, i]))
