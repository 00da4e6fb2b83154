"""The closed loop of arm, drives, PD/PID and computed torque, as python-control blocks.

The loop (every block a python-control system, joined by :func:`control.interconnect`)::

    reference ──► computed torque (nlsys) ──┐
        │                                   + ──► drive_j (ss or FOC nlsys) ──► arm (nlsys)
        └──────► PD/PID (ss) ◄── q, q̇ ──────┘                                      │
                                  ▲───────────────────────────────────────────────┘

Signals are python-control vectors (``q[0]..q[2]``), so the arm, the PD/PID and the
feedforward connect in one line each; only the three single-joint drives are joined per joint.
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
from rplik.manipulator import CylindricalManipulator

__all__ = ["DRIVES", "closed_loop", "initial_state"]

#: Drive models :func:`closed_loop` can put in each joint.
DRIVES = ("reduced", "foc")


def closed_loop(
    arm: CylindricalManipulator,
    drives: JointDrives,
    gains: PidGains,
    *,
    feedforward: bool = True,
    drive: str = "reduced",
    tuning: FocTuning | None = None,
    ff_arm: CylindricalManipulator | None = None,
    include_friction: bool = True,
) -> control.InterconnectedSystem:
    """Build the closed loop of arm, drives, PD/PID and (optionally) computed torque.

    Parameters
    ----------
    arm : CylindricalManipulator
        The simulated arm.
    drives : JointDrives
        Motors and transmissions.
    gains : PidGains
        Feedback gains (motor side).
    feedforward : bool, optional
        Add computed-torque feedforward.
    drive : {"reduced", "foc"}
        Reduced linear drive (default) or full dq machine with field-oriented control.
    tuning : FocTuning, optional
        Drive gains.
    ff_arm : CylindricalManipulator, optional
        Model used by the feedforward (default: ``arm``, i.e. exact).
    include_friction : bool, optional
        Feedforward includes the arm's friction.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``q_ref[0..2], qd_ref[0..2]`` [, ``qdd_ref[0..2]``]; outputs ``q[0..2],
        qd[0..2]`` (rad, m; /s), ``T_e[0..2]`` (N·m), ``i_q[0..2]`` (A). Parameters (for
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
    tuning = FocTuning() if tuning is None else tuning
    systems: list[Any] = [arm_plant(arm, drives, name="arm"), pid_controller(gains, name="pid")]
    conns: list[list[str]] = [["pid.q", "arm.q"], ["pid.qd", "arm.qd"]]
    for j in range(3):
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
    drive_outs = [f"drive{j}.T_e" for j in (1, 2, 3)] + [f"drive{j}.i_sq" for j in (1, 2, 3)]
    return control.interconnect(
        systems,
        connections=conns,
        inplist=[[f"{s}[{i}]" for s in group] for group in inplist for i in range(3)],
        inputs=[sig for n in names for sig in vector_signals(n)],
        outlist=[f"arm.{s}[{i}]" for s in ("q", "qd") for i in range(3)] + drive_outs,
        outputs=[sig for n in ("q", "qd", "T_e", "i_q") for sig in vector_signals(n)],
        ignore_outputs=_unused_outputs(drive),
        name="closed_loop",
    )


def _unused_outputs(drive: str) -> list[str]:
    if drive == "reduced":
        return ["arm.omega_m"]
    names = ("omega_m", "i_sd", "psi_rd", "psi_rq", "T_cmd", "v_sd", "v_sq")
    return [f"drive{j}.{n}" for j in (1, 2, 3) for n in names]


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
    q0, qd0 : numpy.ndarray, shape (3,)
        Joint positions (rad, m, m) and velocities (rad/s, m/s, m/s).
    T_e0 : numpy.ndarray, shape (3,)
        Motor torques, N·m.

    Returns
    -------
    numpy.ndarray, shape (sys.nstates,)
    """
    values: dict[str, float] = {}
    for j in range(3):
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
