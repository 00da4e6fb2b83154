"""The closed loop of arm, drives, PD/PID and computed torque, as python-control blocks.

The loop (every block a python-control system, joined by :func:`control.interconnect`)::

    reference ──► computed torque (nlsys) ──┐
        │                                   + ──► drive_j (ss or FOC nlsys) ──► arm (nlsys)
        └──────► PD/PID (ss) ◄── q, q̇ ──────┘                                      │
                                  ▲───────────────────────────────────────────────┘

Signals are python-control vectors (``q[0]..q[nj-1]`` for a model of ``nj`` joints), so the
arm, the PD/PID and the feedforward connect in one line each; only the single-joint drives
are joined per joint.
"""

from __future__ import annotations

from typing import Any

import control
import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_choice
from rplik.ctrl.feedforward import computed_torque
from rplik.ctrl.pid import PidGains, pid_controller
from rplik.ctrl.plant import JointDrives, arm_plant, vector_signals
from rplik.drives.foc import FocTuning, foc_drive, foc_initial_state
from rplik.drives.reduced import reduced_torque_drive
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator  # noqa: F401 - the doctests use it
from rplik.model_protocol import RobotModel

__all__ = ["DRIVES", "closed_loop", "initial_state"]

#: Drive models :func:`closed_loop` can put in each joint.
DRIVES = ("reduced", "foc")


def closed_loop(
    arm: RobotModel,
    drives: JointDrives,
    gains: PidGains,
    *,
    feedforward: bool = True,
    drive: str = "reduced",
    tuning: FocTuning | None = None,
    ff_arm: RobotModel | None = None,
    include_friction: bool = True,
) -> control.InterconnectedSystem:
    """Build the closed loop of arm, drives, PD/PID and (optionally) computed torque.

    Parameters
    ----------
    arm : RobotModel
        The simulated robot (:class:`rplik.model_protocol.RobotModel`, ``nj`` joints).
    drives : JointDrives
        Motors and transmissions, one per joint.
    gains : PidGains
        Feedback gains (motor side), ``nj`` of each.
    feedforward : bool, optional
        Add computed-torque feedforward.
    drive : {"reduced", "foc"}
        Reduced linear drive (default) or full dq machine with field-oriented control.
    tuning : FocTuning, optional
        Drive gains.
    ff_arm : RobotModel, optional
        Model used by the feedforward (default: ``arm``, i.e. exact).
    include_friction : bool, optional
        Feedforward includes the arm's friction.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``q_ref, qd_ref`` [, ``qdd_ref``]; outputs ``q, qd`` (rad, m; /s), ``T_e``
        (N·m), ``i_q`` (A); ``nj`` signals each (``q_ref[0] .. q_ref[nj-1]``). Parameters (for
        ``control.input_output_response(..., params=)``): the plant's ``arm`` and ``drives``,
        the feedforward's ``ff_arm``, ``ff_drives`` and ``include_friction``.

    Examples
    --------
    >>> from rplik.ctrl import default_drives, design_gains
    >>> arm = CylindricalManipulator()
    >>> d = default_drives()
    >>> sys = closed_loop(arm, d, design_gains(arm, d))
    >>> sys.ninputs, sys.noutputs, sys.input_labels[:2]
    (9, 12, ['q_ref[0]', 'q_ref[1]'])
    """
    check_choice(drive, "drive", DRIVES, "closed_loop")
    nj = arm.n_joints
    if gains.n_joints != nj:
        raise ParameterError(
            f"The 'gains' argument of closed_loop must hold {nj} gains of each kind (one per "
            f"joint of the model). Got {gains.n_joints} instead."
        )
    tuning = FocTuning() if tuning is None else tuning
    systems: list[Any] = [arm_plant(arm, drives, name="arm"), pid_controller(gains, name="pid")]
    conns: list[list[str]] = [["pid.q", "arm.q"], ["pid.qd", "arm.qd"]]
    for j in range(nj):
        name = f"drive{j + 1}"
        if drive == "reduced":
            systems.append(reduced_torque_drive(drives.motors[j], tuning, name=name))
        else:
            systems.append(foc_drive(drives.motors[j], tuning, mechanical=False, name=name))
            conns.append([f"{name}.omega_m", f"arm.omega_m[{j}]"])
        ref = [f"{name}.T_ref", f"pid.T_fb[{j}]"] + ([f"ff.T_ff[{j}]"] if feedforward else [])
        conns += [ref, [f"arm.T_e[{j}]", f"{name}.T_e"]]
    inplist = [["pid.q_ref", "ff.q_ref"], ["pid.qd_ref", "ff.qd_ref"], ["ff.qdd_ref"]]
    names = ["q_ref", "qd_ref", "qdd_ref"]
    if feedforward:
        ff = computed_torque(ff_arm or arm, drives, include_friction=include_friction, name="ff")
        systems.append(ff)
    else:
        inplist, names = [["pid.q_ref"], ["pid.qd_ref"]], names[:2]
    joints = range(1, nj + 1)
    drive_outs = [f"drive{j}.T_e" for j in joints] + [f"drive{j}.i_sq" for j in joints]
    return control.interconnect(
        systems,
        connections=conns,
        inplist=[[f"{s}[{i}]" for s in group] for group in inplist for i in range(nj)],
        inputs=[sig for n in names for sig in vector_signals(n, nj)],
        outlist=[f"arm.{s}[{i}]" for s in ("q", "qd") for i in range(nj)] + drive_outs,
        outputs=[sig for n in ("q", "qd", "T_e", "i_q") for sig in vector_signals(n, nj)],
        ignore_outputs=_unused_outputs(drive, nj),
        name="closed_loop",
    )


def _unused_outputs(drive: str, nj: int) -> list[str]:
    if drive == "reduced":
        return ["arm.omega_m"]
    names = ("omega_m", "i_sd", "psi_rd", "psi_rq", "T_cmd", "v_sd", "v_sq")
    return [f"drive{j}.{n}" for j in range(1, nj + 1) for n in names]


def initial_state(
    sys: control.InterconnectedSystem,
    drives: JointDrives,
    tuning: FocTuning,
    drive: str,
    q0: NDArray[np.float64],
    qd0: NDArray[np.float64],
    T_e0: NDArray[np.float64],
) -> NDArray[np.float64]:
    """State vector of a :func:`closed_loop` at joint state ``q0, qd0`` with torques ``T_e0``.

    The drives are in their steady state for the torques ``T_e0`` (N·m; for the full FOC drive
    :func:`rplik.drives.foc_initial_state`) and the PID's integrators are empty.

    Parameters
    ----------
    sys : control.InterconnectedSystem
        The loop, as :func:`closed_loop` built it.
    drives : JointDrives
        Its motors and transmissions.
    tuning : FocTuning
        Its drive gains.
    drive : {"reduced", "foc"}
        Its drive model.
    q0, qd0 : numpy.ndarray, shape (nj,)
        Joint positions (rad or m) and velocities (rad/s or m/s).
    T_e0 : numpy.ndarray, shape (nj,)
        Motor torques, N·m.

    Returns
    -------
    numpy.ndarray, shape (sys.nstates,)
    """
    values: dict[str, float] = {}
    for j in range(len(q0)):
        values[f"arm_q[{j}]"] = q0[j]
        values[f"arm_qd[{j}]"] = qd0[j]
        values[f"drive{j + 1}_T_e"] = T_e0[j]
        values[f"pid_xi[{j}]"] = 0.0
        if drive == "foc":
            m = drives.motors[j]
            d = foc_drive(m, tuning, mechanical=False)
            x = foc_initial_state(d, m, tuning, omega_m=drives.ratio[j] * qd0[j], T_e=T_e0[j])
            for label, val in zip(d.state_labels, x, strict=True):
                values[f"drive{j + 1}_{label}"] = val
    return np.array([values[s] for s in sys.state_labels])
