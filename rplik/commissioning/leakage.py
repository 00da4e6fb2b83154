"""The leakage split: what terminal tests cannot tell apart, and the convention that settles it.

Seen from its stator terminals the T-equivalent circuit (``Rs, Lls, Lm, Llr, Rr``) has one
parameter too many: every ratio of the stator and rotor turns gives a circuit with the same
impedance at every frequency and slip. What the tests do determine are the four parameters of
the inverse-Γ circuit,

``Ls = Lls + Lm``, ``Lσ = Ls - Lm²/Lr`` (the transient inductance ``σ Ls``),
``R'r = Rr (Lm/Lr)²`` and ``LM = Lm²/Lr = Ls - Lσ``,

and the rotor time constant ``Tr = Lr/Rr = LM/R'r``. Field-oriented control, the torque-speed
curve and every steady state depend on these alone.

A T circuit needs a stated split. IEEE Std 112 distributes the locked-rotor leakage reactance
by NEMA design class (stator share ``X1 / (X1 + X2)``): A 0.5, B 0.4, C 0.3, D 0.5, wound
rotor 0.5 (:data:`LEAKAGE_SPLITS`). :func:`t_circuit` applies a share to the inverse-Γ
parameters, exactly: with ``Lls = k Llr`` (``k = share / (1 - share)``) the magnetising
inductance solves ``k Lm² - LM (k - 1) Lm - LM Ls = 0``.
"""

from __future__ import annotations

import math

from rplik._validation import check_choice, check_in_interval, check_positive
from rplik.drives import InductionMotorParams
from rplik.exceptions import ParameterError

__all__ = [
    "LEAKAGE_SPLITS",
    "inverse_gamma",
    "leakage_share",
    "t_circuit",
    "truth_under_convention",
]

#: Stator share of the leakage, ``X1 / (X1 + X2)``, by NEMA design class (IEEE Std 112).
LEAKAGE_SPLITS: dict[str, float] = {"A": 0.5, "B": 0.4, "C": 0.3, "D": 0.5, "wound": 0.5}


def leakage_share(convention: str | float) -> float:
    """The stator share of the leakage for a design class or an explicit share.

    Parameters
    ----------
    convention : str or float
        A key of :data:`LEAKAGE_SPLITS` (``"A"``, ``"B"``, ``"C"``, ``"D"``, ``"wound"``) or
        a share in (0, 1).

    Returns
    -------
    float
        ``Lls / (Lls + Llr)``.

    Examples
    --------
    >>> leakage_share("B"), leakage_share(0.45)
    (0.4, 0.45)
    """
    if isinstance(convention, str):
        check_choice(convention, "convention", sorted(LEAKAGE_SPLITS), "leakage_share")
        return LEAKAGE_SPLITS[convention]
    share = check_in_interval(convention, "convention", 0.0, 1.0, "leakage_share")
    if share in (0.0, 1.0):
        raise ParameterError(
            f"The 'convention' parameter of leakage_share must be a share in (0, 1). "
            f"Got {convention!r} instead."
        )
    return share


def inverse_gamma(params: InductionMotorParams) -> dict[str, float]:
    """The four parameters the terminals determine, and the rotor time constant.

    Parameters
    ----------
    params : InductionMotorParams
        A T-circuit record.

    Returns
    -------
    dict
        ``Rs`` (ohm), ``Ls``, ``Lsigma``, ``LM`` (H), ``Rr_referred`` (ohm), ``Tr`` (s).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> g = inverse_gamma(load_motor("IM_10HP_400V_50Hz"))
    >>> round(g["Ls"], 6), round(g["Tr"], 4)
    (0.127145, 0.1718)
    """
    ls, lr, lm = params.Ls, params.Lr, params.Lm
    lM = lm * lm / lr
    return {
        "Rs": params.Rs,
        "Ls": ls,
        "Lsigma": ls - lM,
        "LM": lM,
        "Rr_referred": params.Rr * (lm / lr) ** 2,
        "Tr": lr / params.Rr,
    }


def t_circuit(Ls: float, Lsigma: float, Rr_referred: float, share: float) -> dict[str, float]:
    """The T circuit with stator leakage share ``share`` that has these terminal parameters.

    Parameters
    ----------
    Ls : float
        Stator self inductance, H.
    Lsigma : float
        Transient inductance ``σ Ls``, H (``0 < Lsigma < Ls``).
    Rr_referred : float
        Rotor resistance of the inverse-Γ circuit, ohm.
    share : float
        ``Lls / (Lls + Llr)``, in (0, 1) (:func:`leakage_share`).

    Returns
    -------
    dict
        ``Lls``, ``Llr``, ``Lm`` (H) and ``Rr`` (ohm).

    Raises
    ------
    ParameterError
        If ``Lsigma`` is not between 0 and ``Ls``.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("IM_10HP_400V_50Hz")
    >>> g = inverse_gamma(m)
    >>> tc = t_circuit(g["Ls"], g["Lsigma"], g["Rr_referred"], 0.5)
    >>> round(tc["Lm"] / m.Lm, 12), round(tc["Rr"] / m.Rr, 12)
    (1.0, 1.0)
    """
    for name, value in (("Ls", Ls), ("Lsigma", Lsigma), ("Rr_referred", Rr_referred)):
        check_positive(value, name, "t_circuit")
    if not Lsigma < Ls:
        raise ParameterError(
            f"t_circuit needs 0 < Lsigma < Ls (a positive magnetising inductance). "
            f"Got Lsigma={Lsigma!r}, Ls={Ls!r} instead."
        )
    k = share / (1.0 - share)
    lM = Ls - Lsigma
    b = lM * (k - 1.0)
    lm = (b + math.sqrt(b * b + 4.0 * k * lM * Ls)) / (2.0 * k)
    lls = Ls - lm
    llr = lls / k
    lr = lm + llr
    return {"Lls": lls, "Llr": llr, "Lm": lm, "Rr": Rr_referred * (lr / lm) ** 2}


def truth_under_convention(
    params: InductionMotorParams, convention: str | float = "A"
) -> dict[str, float]:
    """The parameters identification is held to: the record's terminal parameters, split.

    ``Rs``, ``J`` and ``B`` as they are; the T circuit by the same leakage split as the
    identification applies (the record's inverse-Γ parameters, split by the convention). For
    the 14 catalogue presets (``Lls = Llr``) under design A it is the record itself.

    Parameters
    ----------
    params : InductionMotorParams
        The simulated machine.
    convention : str or float, optional
        The leakage split the identification applies
        (:func:`~rplik.commissioning.leakage_share`).

    Returns
    -------
    dict of str to float
        The keys of ``motor.json``'s parameters: ``Rs_ohm``, ``Rr_ohm``, ``Lls_H``, ``Llr_H``, ``Lm_H``, ``J_kg_m2``, ``B_N_m_s``.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("IM_10HP_400V_50Hz")
    >>> round(truth_under_convention(m)["Lm_H"] / m.Lm, 12)
    1.0
    """
    g = inverse_gamma(params)
    tc = t_circuit(g["Ls"], g["Lsigma"], g["Rr_referred"], leakage_share(convention))
    return {
        "Rs_ohm": params.Rs,
        "Rr_ohm": tc["Rr"],
        "Lls_H": tc["Lls"],
        "Llr_H": tc["Llr"],
        "Lm_H": tc["Lm"],
        "J_kg_m2": params.J,
        "B_N_m_s": params.B,
    }
