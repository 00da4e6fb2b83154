"""What every rplik estimator shares: the shape layout, argument checks and the result object.

Canonical shapes (``M = dim_x`` parameters, ``n`` samples, ``r`` regressor rows per sample):

- one output (``dim_z = 1``): ``x`` (M,), ``H`` (M,), ``z`` (1,); ``Hs`` (n, M), ``zs`` (n, 1).
- ``dim_z`` outputs sharing one regressor row (``shared_regressor=True``, ``r = 1``):
  ``x`` (M, dim_z), one column per output; ``H`` (M,); ``z`` (dim_z,); ``Hs`` (n, M),
  ``zs`` (n, dim_z). One ``P`` serves every column.
- ``dim_z`` rows per sample for one parameter vector (default, ``r = dim_z``):
  ``x`` (M,); ``H`` (dim_z, M); ``z`` (dim_z,); ``Hs`` (n, dim_z, M), ``zs`` (n, dim_z).

For one output, ``z`` may also be a scalar, ``H`` a ``(1, M)`` row, ``zs`` of shape ``(n,)`` and
``Hs`` of shape ``(n, 1, M)``. ``P`` is always ``(M, M)``; ``K`` is ``(M, r)`` and ``S`` is
``(r, r)`` where ``r`` is the number of regressor rows per sample (1 when the regressor is shared).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, as_float_array, check_int, check_positive
from rplik.exceptions import ConvergenceError, NonFiniteError, ParameterError, ShapeError

__all__ = ["FilterResult", "Layout"]


class Layout:
    """Map the public shapes of one estimator onto the kernels' ``(r, q)`` form.

    Parameters
    ----------
    dim_x : int
        Number of parameters per output column ``M``.
    dim_z : int
        Number of measured values per sample.
    shared_regressor : bool
        True when the ``dim_z`` outputs share one regressor row.
    owner : str
        Class name used in error messages.
    """

    def __init__(self, dim_x: int, dim_z: int, shared_regressor: bool, owner: str) -> None:
        dim_x = check_int(dim_x, "dim_x", owner)
        dim_z = check_int(dim_z, "dim_z", owner)
        if not isinstance(shared_regressor, (bool, np.bool_)):
            raise ParameterError(
                f"The 'shared_regressor' parameter of {owner} must be a bool. "
                f"Got {shared_regressor!r} instead."
            )
        self.owner = owner
        self.M = int(dim_x)
        self.dim_z = int(dim_z)
        self.shared = bool(shared_regressor) or self.dim_z == 1
        self.r = 1 if self.shared else self.dim_z
        self.q = self.dim_z if self.shared else 1
        self.x_shape: tuple[int, ...] = (self.M,) if self.q == 1 else (self.M, self.q)
        self.z_shape = (self.dim_z,)
        self.h_shape: tuple[int, ...] = (self.M,) if self.r == 1 else (self.r, self.M)
        self.P_shape = (self.M, self.M)
        self.z_ok = frozenset({(self.dim_z,)} | ({(), (1, 1)} if self.dim_z == 1 else set()))
        self.h_ok = frozenset({self.h_shape, (self.r, self.M)})

    # -- one sample ---------------------------------------------------------------------------
    def real(self, value: ArrayLike, name: str, where: str = "") -> NDArray[np.float64]:
        """``value`` as a float array; strings, complex numbers and ragged lists are refused."""
        owner = f"{self.owner}{where}"
        try:
            arr = np.asarray(value)
        except ValueError:  # numpy refuses ragged nested sequences
            raise ShapeError(
                f"The '{name}' argument of {owner} must be a rectangular array of real numbers. "
                "Got a ragged sequence instead."
            ) from None
        if arr.dtype.kind not in "biuf":
            what = {"c": "complex numbers", "U": "strings", "S": "bytes", "O": "objects"}
            raise ParameterError(
                f"The '{name}' argument of {owner} must hold real numbers. Got "
                f"{what.get(arr.dtype.kind, f'dtype {arr.dtype}')} instead."
            )
        return arr.astype(float, copy=False)

    def z_internal(self, z: ArrayLike) -> NDArray[np.float64]:
        """``z`` as an ``(r, q)`` float array (finiteness is checked by the kernel)."""
        return self._one(z, "z", self.z_ok, self.z_shape).reshape(self.r, self.q)

    def h_internal(self, H: ArrayLike) -> NDArray[np.float64]:
        """``H`` as an ``(r, M)`` float array."""
        return self._one(H, "H", self.h_ok, self.h_shape).reshape(self.r, self.M)

    def _one(
        self, value: ArrayLike, name: str, ok: frozenset[tuple[int, ...]], shape: tuple[int, ...]
    ) -> NDArray[np.float64]:
        """One sample's ``value`` as a float array of one of the ``ok`` shapes."""
        arr = self.real(value, name, ".update")
        if arr.shape not in ok:
            raise ShapeError(
                f"The '{name}' argument of {self.owner}.update must have shape {shape}. "
                f"Got shape {arr.shape} instead."
            )
        return arr

    # -- whole sequences ----------------------------------------------------------------------
    def zs_internal(
        self, zs: ArrayLike, name: str = "zs", *, check_finite: bool = True
    ) -> NDArray[np.float64]:
        """``zs`` as a C-contiguous ``(n, r, q)`` array, checked finite unless told not to."""
        arr = self.real(zs, name)
        if self.dim_z == 1 and arr.ndim == 1:
            arr = arr[:, None]
        convert = as_finite_array if check_finite else as_float_array
        arr = convert(arr, name, (None, self.dim_z), self.owner)
        if arr.shape[0] == 0:
            raise ShapeError(f"The '{name}' argument of {self.owner} holds no samples.")
        return np.ascontiguousarray(arr.reshape(arr.shape[0], self.r, self.q))

    def hs_internal(
        self, Hs: ArrayLike, n: int, name: str = "Hs", *, check_finite: bool = True
    ) -> NDArray[np.float64]:
        """``Hs`` as a C-contiguous ``(n, r, M)`` array, checked finite unless told not to."""
        arr = self.real(Hs, name)
        if self.r == 1 and arr.ndim == 3 and arr.shape[1] == 1:
            arr = arr[:, 0, :]
        shape = (n, self.M) if self.r == 1 else (n, self.r, self.M)
        convert = as_finite_array if check_finite else as_float_array
        arr = convert(arr, name, shape, self.owner)
        return np.ascontiguousarray(arr.reshape(n, self.r, self.M))

    def x_internal(self, x: ArrayLike, name: str = "x") -> NDArray[np.float64]:
        """A state in public shape -> finite ``(M, q)`` array."""
        arr = as_finite_array(x, name, self.x_shape, self.owner)
        return arr.reshape(self.M, self.q)

    def x_public(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(..., M, q)`` -> ``(..., M)`` or ``(..., M, q)``."""
        return X[..., 0] if self.q == 1 else X

    def z_public(self, Z: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(..., r, q)`` -> ``(..., dim_z)``."""
        return Z.reshape(*Z.shape[:-2], self.dim_z)


def covariance_from(P0: ArrayLike, M: int, owner: str, name: str = "P0") -> NDArray[np.float64]:
    """Turn a scalar, a diagonal vector or a full matrix into an SPD ``(M, M)`` covariance.

    Raises
    ------
    ParameterError
        If a scalar or diagonal entry is not positive, or a matrix is not symmetric positive
        definite.
    ShapeError, NonFiniteError
        If the shape is not ``()``, ``(M,)`` or ``(M, M)`` or a value is not finite.
    """
    arr = np.asarray(P0, dtype=float) if not isinstance(P0, np.ndarray) else P0.astype(float)
    if arr.ndim == 0:
        return check_positive(float(arr), name, owner) * np.eye(M)
    if arr.ndim == 1:
        arr = as_finite_array(arr, name, (M,), owner)
        if np.any(arr <= 0):
            raise ParameterError(
                f"The '{name}' parameter of {owner} must have positive diagonal entries. "
                f"Got {arr.tolist()!r} instead."
            )
        return np.diag(arr)
    arr = as_finite_array(arr, name, (M, M), owner)
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-14 * max(1.0, np.abs(arr).max())):
        raise ParameterError(f"The '{name}' parameter of {owner} must be a symmetric matrix.")
    try:
        np.linalg.cholesky(arr)
    except np.linalg.LinAlgError as exc:
        raise ParameterError(
            f"The '{name}' parameter of {owner} must be positive definite."
        ) from exc
    return 0.5 * (arr + arr.T)


def history_arrays(n: int, *shapes: tuple[int, ...]) -> list[NDArray[np.float64]]:
    """Uninitialised ``(n, *shape)`` float arrays, one per shape, carved from one allocation.

    A batch run fills several histories of ``n`` samples. One buffer instead of one array per
    history makes a repeated ``batch_filter`` call about twice as fast at ``M = 4``: the
    allocator can hand the same block back on the next call instead of returning the memory
    to the operating system and faulting it in again page by page. Each returned array is a
    C-contiguous view of its own segment of the buffer.

    Examples
    --------
    >>> xs, ll = history_arrays(5, (3,), ())
    >>> xs.shape, ll.shape, xs.flags.c_contiguous
    ((5, 3), (5,), True)
    """
    sizes = [n * math.prod(shape) for shape in shapes]
    buffer = np.empty(sum(sizes))
    out = []
    start = 0
    for shape, size in zip(shapes, sizes, strict=True):
        out.append(buffer[start : start + size].reshape((n, *shape)))
        start += size
    return out


_LOG_2PI = math.log(2.0 * math.pi)


def innovation_log_likelihood(
    y: NDArray[np.float64], S: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Gaussian log-likelihood of innovations under the unit-noise model, one value per sample.

    Parameters
    ----------
    y : numpy.ndarray
        Innovations ``(n, dim_z)``, ``dim_z = r q``: ``r`` regressor rows by ``q`` parameter
        columns, flattened row-major as in :class:`FilterResult`.
    S : numpy.ndarray
        Normalised innovation covariances ``(n, r, r)``; each of the ``q`` columns of the
        innovation is an independent draw with covariance ``S``.

    Returns
    -------
    numpy.ndarray
        ``-0.5 (q (r log 2π + log det S_k) + Σ_c y_c^T S_k^-1 y_c)`` for each ``k``; NaN where
        ``S_k`` is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> ll = innovation_log_likelihood(np.array([[0.0], [1.0]]), np.ones((2, 1, 1)))
    >>> bool(np.allclose(ll, [-0.5 * np.log(2 * np.pi), -0.5 * (np.log(2 * np.pi) + 1.0)]))
    True
    """
    n, r = S.shape[0], S.shape[1]
    Y = y.reshape(n, r, -1)
    q = Y.shape[2]
    with np.errstate(invalid="ignore", divide="ignore"):
        if r == 1:
            s = S[:, 0, 0]
            maha = np.einsum("nc,nc->n", Y[:, 0, :], Y[:, 0, :]) / s
            logdet = np.log(s)
        else:
            ok = np.all(np.isfinite(S), axis=(1, 2))
            S_safe = np.where(ok[:, None, None], S, np.eye(r)[None])
            _, logdet = np.linalg.slogdet(S_safe)
            maha = np.einsum("nrc,nrc->n", Y, np.linalg.solve(S_safe, Y))
            logdet = np.where(ok, logdet, np.nan)
    return -0.5 * (q * (r * _LOG_2PI + logdet) + maha)


def check_finite_or_raise(status: int, owner: str, lam: float | None = None) -> None:
    """Turn a kernel status code into the error the user sees (``lam``: the forgetting factor)."""
    if status == 1:
        raise NonFiniteError(
            f"The 'z' argument of {owner}.update must be finite; the state was left unchanged."
        )
    if status == 2:
        raise NonFiniteError(
            f"The 'H' argument of {owner}.update must be finite; the state was left unchanged."
        )
    if status == 3:
        raise ConvergenceError(covariance_failure_message(owner, "this update", lam))


def covariance_failure_message(owner: str, where: str, lam: float | None = None) -> str:
    """Why the explicit covariance of ``owner`` broke down at ``where``, and what to do.

    At ``lam < 1`` the cause is covariance wind-up; at ``lam = 1`` ``P`` only shrinks, so
    it is rounding (typically a large ``P0``, >= 1e10) that made ``P`` indefinite; with
    ``lam`` unknown both are named. Every variant points to :class:`SquareRootRLS`.

    Examples
    --------
    >>> "rounding" in covariance_failure_message("RLS", "sample 3", 1.0)
    True
    >>> "wind-up" in covariance_failure_message("RLS", "sample 3", 1.0)
    False
    """
    if lam is None:
        return WINDUP_MESSAGE.format(owner=owner, where=where)
    if lam < 1.0:
        return _WINDUP.format(owner=owner, where=where) + _UNCHANGED
    return _ROUNDING.format(owner=owner, where=where) + _UNCHANGED


_WINDUP = (
    "The covariance P of {owner} overflowed at {where} (covariance wind-up: the regressors do "
    "not excite every direction and lam < 1 inflates P by 1/lam per step). Set 'max_trace' to "
    "bound trace(P), raise 'lam', or excite the system better (a square-root filter does "
    "not cure wind-up)."
)
_ROUNDING = (
    "The covariance P of {owner} lost positive definiteness at {where}: at lam = 1 P only "
    "shrinks, so this is rounding in the explicit update of P (typical with P0 >= 1e10). Use "
    "SquareRootRLS (make_estimator('rls-sqrt'), P0='diffuse' for no prior), which propagates "
    "a factor of P and stays positive definite by construction, or a smaller P0."
)
_UNCHANGED = " The state was left unchanged."

#: The message when the forgetting factor is not known: both causes, both cures.
WINDUP_MESSAGE = (
    "The covariance P of {owner} stopped being finite and positive definite at {where}: with "
    "lam < 1 this is covariance wind-up (the regressors do not excite every direction and P "
    "grows by 1/lam per step: set 'max_trace', raise 'lam' or excite the system better); with "
    "lam = 1 it is rounding in the explicit update of P (typical with P0 >= 1e10). "
    "SquareRootRLS (make_estimator('rls-sqrt')) propagates a factor of P and stays positive "
    "definite by construction." + _UNCHANGED
)


@dataclass(frozen=True)
class FilterResult:
    """History of an estimator over a sequence, time first.

    Attributes
    ----------
    x : numpy.ndarray
        Estimates after each sample (a-posteriori), shape ``(n, M)`` or ``(n, M, dim_z)``.
    x_start : numpy.ndarray
        Estimate before the first sample (``x_prior`` is derived from it and ``x``).
    P : numpy.ndarray or None
        Covariances after each sample ``(n, M, M)``; None when not stored.
    K : numpy.ndarray
        Gains ``(n, M, r)``.
    y : numpy.ndarray
        Innovations ``z_k - H_k x_prior_k`` ``(n, dim_z)``, in the units of ``z``.
    S : numpy.ndarray
        Normalised innovation covariances ``(n, r, r)`` (unit measurement-noise variance).
    zs : numpy.ndarray
        The measurements ``(n, dim_z)``.
    log_likelihood : numpy.ndarray
        Log-likelihood of each innovation under the unit-noise model ``(n,)`` (derived from
        ``y`` and ``S`` when first read).
    meta : dict
        Provenance, e.g. ``{"estimator": repr(estimator)}``.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import RecursiveLeastSquares
    >>> Hs = np.column_stack([np.ones(50), np.linspace(0.0, 1.0, 50)])
    >>> rls = RecursiveLeastSquares(dim_x=2, P0=1e6)
    >>> res = rls.batch_filter(Hs @ [2.0, -1.0], Hs, store_covariance=True)
    >>> res.n_steps, res.x.shape, res.P.shape
    (50, (50, 2), (50, 2, 2))
    >>> bool(np.allclose(res.z_pred[-1], res.zs[-1] - res.y[-1]))
    True
    """

    x: NDArray[np.float64]
    x_start: NDArray[np.float64]
    P: NDArray[np.float64] | None
    K: NDArray[np.float64]
    y: NDArray[np.float64]
    S: NDArray[np.float64]
    zs: NDArray[np.float64]
    meta: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def log_likelihood(self) -> NDArray[np.float64]:
        """Log-likelihood of each innovation ``(n,)``, computed from ``y`` and ``S`` on access.

        Deriving it (once, vectorised) instead of storing it keeps it consistent with ``y``
        and ``S`` by construction and keeps a logarithm per sample out of the filter loop.
        """
        return innovation_log_likelihood(self.y, self.S)

    @property
    def n_steps(self) -> int:
        """Number of samples."""
        return int(self.x.shape[0])

    @property
    def x_prior(self) -> NDArray[np.float64]:
        """Estimates before each sample: ``x_start`` then ``x[:-1]`` (built on access)."""
        return np.concatenate([self.x_start[None], self.x[:-1]])

    @property
    def z_pred(self) -> NDArray[np.float64]:
        """One-step-ahead (a-priori) predictions ``H_k x_prior_k = z_k - y_k``, ``(n, dim_z)``."""
        return self.zs - self.y

    def to_frame(
        self, param_names: list[str] | None = None, output_names: list[str] | None = None
    ) -> Any:
        """Return the estimates, predictions and innovations as a pandas DataFrame.

        Parameters
        ----------
        param_names : list of str, optional
            Names of the ``M`` parameters (default ``x0, x1, ...``).
        output_names : list of str, optional
            Names of the ``dim_z`` outputs (default ``z0, z1, ...``).

        Returns
        -------
        pandas.DataFrame
            One row per sample (index ``k``); columns ``<param>`` (one output) or
            ``<param>[<output>]`` (several outputs sharing a regressor), ``<output> predicted``
            (the a-priori prediction), ``<output> innovation`` and ``log_likelihood``.

        Examples
        --------
        >>> import numpy as np
        >>> from rplik.filters import RecursiveLeastSquares
        >>> Hs = np.random.default_rng(0).normal(size=(5, 2))
        >>> rls = RecursiveLeastSquares(2, 2, shared_regressor=True)
        >>> frame = rls.batch_filter(Hs @ np.eye(2), Hs).to_frame(output_names=["q1", "q2"])
        >>> list(frame.columns)  # doctest: +NORMALIZE_WHITESPACE
        ['x0[q1]', 'x1[q1]', 'x0[q2]', 'x1[q2]', 'q1 predicted', 'q2 predicted',
         'q1 innovation', 'q2 innovation', 'log_likelihood']
        """
        import pandas as pd

        M = self.x.shape[1]
        dim_z = self.y.shape[1]
        pn = list(param_names) if param_names is not None else [f"x{i}" for i in range(M)]
        on = list(output_names) if output_names is not None else [f"z{j}" for j in range(dim_z)]
        if len(pn) != M:
            raise ShapeError(f"The 'param_names' argument must have {M} names. Got {len(pn)}.")
        if len(on) != dim_z:
            raise ShapeError(f"The 'output_names' argument must have {dim_z} names. Got {len(on)}.")
        cols: dict[str, NDArray[np.float64]] = {}
        if self.x.ndim == 2:
            for i, p in enumerate(pn):
                cols[p] = self.x[:, i]
        else:
            for j, o in enumerate(on):
                for i, p in enumerate(pn):
                    cols[f"{p}[{o}]"] = self.x[:, i, j]
        for j, o in enumerate(on):
            cols[f"{o} predicted"] = self.z_pred[:, j]
        for j, o in enumerate(on):
            cols[f"{o} innovation"] = self.y[:, j]
        cols["log_likelihood"] = self.log_likelihood
        frame = pd.DataFrame(cols)
        frame.index.name = "k"
        return frame


def reset_protocol_attributes(est: Any, X: NDArray[np.float64], P: NDArray[np.float64]) -> None:
    """Set filterpy's attribute vocabulary on ``est`` for a fresh start from ``X``, ``P``.

    ``x``, ``P`` and their prior/posterior copies; zero gain, innovation and ``S``; NaN ``z``
    (no measurement yet); zero ``H``; log-likelihood 0. Shared by every estimator's ``reset``.
    """
    lay = est._layout
    est.x = X.reshape(lay.x_shape)
    est.P = P
    est.x_prior = est.x.copy()
    est.P_prior = P.copy()
    est.x_post = est.x.copy()
    est.P_post = P.copy()
    est.K = np.zeros((lay.M, lay.r))
    est.y = np.zeros(lay.z_shape)
    est.S = np.zeros((lay.r, lay.r))
    est.z = np.full(lay.z_shape, np.nan)  # NaN: no measurement (yet)
    est.H = np.zeros(lay.h_shape)
    est._has_H = False
    est.log_likelihood = 0.0
