r"""Numerical base parameters of any robot: QR with column pivoting.

The regressor ``W`` ``(n nj, p)`` stacked over ``n`` random states is factored as
``W P = Q R`` with column pivoting. Its numerical rank ``b`` is the number of diagonal
entries with ``|R_kk| > tol |R_11|`` (``tol = 1e-9`` by default, relative, stated in
:attr:`BaseParameters.tolerance`). With ``R = [[R1, R2], [0, 0]]`` the first ``b`` pivoted
columns are independent and

.. math::

    \beta = \theta_1 + R_1^{-1} R_2\,\theta_2, \qquad Y\theta = Y_1 \beta ,

so each base parameter is one standard parameter (the "pivot") plus a linear
combination of the parameters whose columns depend on the pivots. Coefficients below
``1e-10`` in magnitude are set to zero (they are round-off).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

__all__ = ["BaseParameters", "base_parameters", "random_states"]


@dataclass(frozen=True, eq=False)
class BaseParameters:
    """The base (identifiable) parameters of a robot model.

    Attributes
    ----------
    names : tuple of str
        Each base parameter is named after its pivot standard parameter, with ``R``
        appended when others are regrouped into it (``ZZ1R = ZZ1 + XX2 + ...``, ``FV3``).
    columns : numpy.ndarray of int
        The ``b`` regressor columns (standard parameters) that stay: ``Y_b = Y[..., columns]``.
    map : numpy.ndarray, shape (b, p)
        ``beta = map @ theta``.
    parameter_names : tuple of str
        Names of the ``p`` standard parameters.
    tolerance : float
        Relative rank tolerance on ``|R_kk| / |R_11|``.
    singular_ratio : float
        ``|R_bb| / |R_11|`` of the last base column kept (> tolerance).

    Examples
    --------
    >>> from rplik import CylindricalManipulator
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import rpp_dh
    >>> rows, links = rpp_dh(CylindricalManipulator())
    >>> rpp = SerialManipulator.from_dh(rows, links=links, friction="viscous+coulomb")
    >>> print(str(rpp.base).splitlines()[0])
    ZZ1R = ZZ1 + ZZ2 + YY3
    >>> len(rpp.base)
    11
    """

    names: tuple[str, ...]
    columns: NDArray[np.intp]
    map: NDArray[np.float64]
    parameter_names: tuple[str, ...]
    tolerance: float
    singular_ratio: float

    def __len__(self) -> int:
        return len(self.names)

    @property
    def expressions(self) -> tuple[str, ...]:
        """Each base parameter as its combination of standard parameters, e.g. ``ZZ1 + M2``."""
        out = []
        for row in self.map:
            terms = []
            for k in np.flatnonzero(row):
                c, name = row[k], self.parameter_names[k]
                if np.isclose(abs(c), 1.0, rtol=0, atol=1e-12):
                    term = name
                else:
                    term = f"{abs(c):.6g}*{name}"
                sign = "-" if c < 0 else "+"
                terms.append((sign, term))
            text = ("-" if terms[0][0] == "-" else "") + terms[0][1]
            text += "".join(f" {s} {t}" for s, t in terms[1:])
            out.append(text)
        return tuple(out)

    def __str__(self) -> str:
        width = max(len(n) for n in self.names)
        return "\n".join(
            f"{n:<{width}} = {e}" for n, e in zip(self.names, self.expressions, strict=True)
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (names, expressions, map, tolerance)."""
        return {
            "names": list(self.names),
            "expressions": list(self.expressions),
            "columns": [self.parameter_names[c] for c in self.columns],
            "parameter_names": list(self.parameter_names),
            "map": self.map.tolist(),
            "rank_tolerance": self.tolerance,
            "singular_ratio": self.singular_ratio,
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict(), indent=2)


def random_states(
    robot: Any, n: int, seed: int = 0
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``n`` random ``(q, qd, qdd)`` within the joint limits (``[-pi, pi]`` where unlimited)."""
    rng = np.random.default_rng(seed)
    lim = np.clip(np.array(robot.joint_limits, dtype=float), -1e6, 1e6)
    bad = (lim[:, 1] - lim[:, 0] > 2 * np.pi) | (lim[:, 1] <= lim[:, 0])
    lim[bad] = [-np.pi, np.pi]
    q = rng.uniform(lim[:, 0], lim[:, 1], size=(n, robot.n_joints))
    qd = rng.uniform(-2, 2, size=q.shape)
    qdd = rng.uniform(-5, 5, size=q.shape)
    return q, qd, qdd


def base_parameters(
    robot: Any, n_samples: int = 200, seed: int = 0, tolerance: float = 1e-9
) -> BaseParameters:
    """Base parameters of ``robot`` (anything with ``regressor`` and ``parameter_names``).

    Parameters
    ----------
    robot : SerialManipulator
        The model.
    n_samples : int
        Random states stacked (each adds ``nj`` rows).
    seed : int
        Seed of the random states.
    tolerance : float
        Relative rank tolerance on the pivoted QR diagonal.

    Returns
    -------
    BaseParameters

    Examples
    --------
    >>> from rplik.robots import SerialManipulator, base_parameters
    >>> from rplik.robots.tables import panda_dh
    >>> len(base_parameters(SerialManipulator.from_dh(panda_dh(), "modified")))
    64
    """
    q, qd, qdd = random_states(robot, n_samples, seed)
    w = robot.regressor(q, qd, qdd).reshape(-1, len(robot.parameter_names))
    _, r, perm = scipy.linalg.qr(w, mode="economic", pivoting=True)
    diag = np.abs(np.diag(r))
    rank = int(np.sum(diag > tolerance * diag[0]))
    r1, r2 = r[:rank, :rank], r[:rank, rank:]
    coeff = scipy.linalg.solve_triangular(r1, r2)
    coeff[np.abs(coeff) < 1e-10] = 0.0
    p = w.shape[1]
    k = np.zeros((rank, p))
    k[np.arange(rank), perm[:rank]] = 1.0
    k[:, perm[rank:]] = coeff
    order = np.argsort(perm[:rank])  # keep the standard parameters' order
    columns = perm[:rank][order]
    k = k[order]
    names = tuple(
        robot.parameter_names[c] + ("R" if np.count_nonzero(row) > 1 else "")
        for c, row in zip(columns, k, strict=True)
    )
    return BaseParameters(
        names=names,
        columns=columns,
        map=k,
        parameter_names=tuple(robot.parameter_names),
        tolerance=tolerance,
        singular_ratio=float(diag[rank - 1] / diag[0]),
    )
