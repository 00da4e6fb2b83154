"""Seeded measurement-noise models of the paper's Section 5.2.

The paper says both "white noise with standard deviation 0.05" and "the signal to
noise ratio is 10 dB". One fixed σ gives a different SNR on every signal (on
rplik's default helix σ = 0.05 is between about 5 and 12 dB depending on the
channel), so the two statements cannot both hold; rplik implements both, plus a
non-Gaussian case with outliers (the paper's "non-Gaussian noise ... outliers"):

* ``"gaussian"``: white Gaussian noise of standard deviation ``sigma`` on every channel;
* ``"snr"``: white Gaussian noise with power ``10^(-snr_db/10)`` times each
  channel's signal power (its variance: the constant part carries no information);
* ``"outliers"``: the Gaussian noise plus, on a fraction ``outlier_fraction`` of
  the samples (chosen independently per channel), an impulse of ``outlier_scale · sigma``
  with random sign;
* ``"none"``.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_choice, check_in_interval, check_positive
from rplik.exceptions import ParameterError, ShapeError

if TYPE_CHECKING:  # the sensor model only calls the resolutions' methods
    from rplik.datasets.units import EncoderResolution

__all__ = [
    "NOISE_KINDS",
    "NOISE_TARGETS",
    "PAPER_NOISE_CASES",
    "NoiseSpec",
    "SensorNoise",
    "SensorReadings",
    "add_noise",
    "case_seed",
    "measure",
    "per_joint",
    "sensor_readings",
]

NOISE_KINDS = ("none", "gaussian", "snr", "outliers")
#: Which measurements noise corrupts: tip positions, joint values, or both.
NOISE_TARGETS = ("inputs", "outputs", "both")


@dataclass(frozen=True)
class NoiseSpec:
    """A measurement-noise model.

    Parameters
    ----------
    kind : {"none", "gaussian", "snr", "outliers"}
        The model (see the module docstring).
    sigma : float
        Standard deviation of the white noise, in the units of each signal
        (the paper's 0.05).
    snr_db : float
        Signal-to-noise ratio for ``kind="snr"``, dB (the paper's 10 dB).
    outlier_fraction : float
        Fraction of samples hit by an outlier, in [0, 1).
    outlier_scale : float
        Outlier size in multiples of ``sigma``.

    Examples
    --------
    >>> NoiseSpec("gaussian", sigma=0.05).describe()
    'white Gaussian noise, σ = 0.05'
    >>> NoiseSpec("snr", snr_db=10.0).describe()
    'white Gaussian noise at SNR = 10 dB per channel'
    """

    kind: str = "gaussian"
    sigma: float = 0.05
    snr_db: float = 10.0
    outlier_fraction: float = 0.02
    outlier_scale: float = 10.0

    def __post_init__(self) -> None:
        check_choice(self.kind, "kind", NOISE_KINDS, "NoiseSpec")
        check_positive(self.sigma, "sigma", "NoiseSpec", strict=False)
        as_finite_array(self.snr_db, "snr_db", (), "NoiseSpec")
        check_in_interval(
            self.outlier_fraction, "outlier_fraction", 0.0, 1.0, "NoiseSpec", closed="left"
        )
        check_positive(self.outlier_scale, "outlier_scale", "NoiseSpec", strict=False)

    def describe(self) -> str:
        """A one-line description for reports."""
        if self.kind == "none":
            return "noise-free"
        if self.kind == "gaussian":
            return f"white Gaussian noise, σ = {self.sigma:g}"
        if self.kind == "snr":
            return f"white Gaussian noise at SNR = {self.snr_db:g} dB per channel"
        return (
            f"white Gaussian noise σ = {self.sigma:g} plus outliers of ±{self.outlier_scale:g}σ "
            f"on {100 * self.outlier_fraction:g} % of the samples"
        )


def add_noise(signal: ArrayLike, spec: NoiseSpec, rng: np.random.Generator) -> NDArray[np.float64]:
    """Return ``signal`` plus noise drawn from ``rng`` (the input is not modified).

    Parameters
    ----------
    signal : array_like, shape (n, channels)
        Time-first signals.
    spec : NoiseSpec
        The noise model.
    rng : numpy.random.Generator
        The source of randomness: the same generator state gives the same noise.

    Returns
    -------
    numpy.ndarray, shape (n, channels)
        The noisy signals, in the units of ``signal``.

    Examples
    --------
    >>> import numpy as np
    >>> clean = np.zeros((1000, 2))
    >>> noisy = add_noise(clean, NoiseSpec(sigma=0.05), np.random.default_rng(1))
    >>> bool(abs(noisy.std() - 0.05) < 0.005)
    True
    """
    x = as_finite_array(signal, "signal", (None, None), "add_noise")
    if spec.kind == "none":
        return x.copy()
    if spec.kind == "snr":
        power = x.var(axis=0)
        sigma = np.sqrt(power * 10 ** (-spec.snr_db / 10))
        return x + rng.normal(size=x.shape) * sigma
    noisy = x + rng.normal(scale=spec.sigma, size=x.shape)
    if spec.kind == "outliers":
        hit = rng.random(size=x.shape) < spec.outlier_fraction
        signs = rng.choice([-1.0, 1.0], size=x.shape)
        noisy = noisy + hit * signs * spec.outlier_scale * spec.sigma
    return noisy


#: The noise cases of the reproduction: ``"noise-free"`` feeds the paper's Table 3,
#: ``"noisy"`` (σ = 0.05) its Table 4; the SNR and outlier cases are rplik's additions.
PAPER_NOISE_CASES: tuple[tuple[str, NoiseSpec], ...] = (
    ("noise-free", NoiseSpec("none")),
    ("noisy", NoiseSpec("gaussian", sigma=0.05)),
    ("snr-10db", NoiseSpec("snr", snr_db=10.0)),
    ("outliers", NoiseSpec("outliers", sigma=0.05)),
)


def case_seed(seed: int, label: str) -> np.random.SeedSequence:
    """The seed sequence of one named case: independent of the other cases and their order.

    Parameters
    ----------
    seed : int
        The experiment's seed.
    label : str
        The case's label (e.g. ``"noisy"``); its CRC-32 is the spawn key.

    Returns
    -------
    numpy.random.SeedSequence
        The same for the same ``(seed, label)``, whatever other cases exist.

    Examples
    --------
    >>> a = case_seed(0, "noisy").generate_state(1)
    >>> b = case_seed(0, "noisy").generate_state(1)
    >>> bool((a == b).all()), bool((a != case_seed(0, "outliers").generate_state(1)).all())
    (True, True)
    """
    return np.random.SeedSequence(int(seed), spawn_key=(zlib.crc32(label.encode("utf-8")),))


def measure(
    p: ArrayLike,
    q: ArrayLike,
    spec: NoiseSpec,
    noise_on: str,
    rng: np.random.Generator,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Measured tip positions and joint values: the true ones plus noise where ``noise_on`` says.

    Positions are corrupted first, then joint values, each from ``rng``.

    Parameters
    ----------
    p, q : array_like, shape (n, 3)
        True tip positions (m) and joint values (rad, m, m).
    spec : NoiseSpec
        The noise model.
    noise_on : {"inputs", "outputs", "both"}
        Corrupt the positions (the regressors' inputs), the joint values (the
        identified outputs), or both.
    rng : numpy.random.Generator
        The source of randomness.

    Returns
    -------
    p_measured, q_measured : numpy.ndarray
        New arrays; the inputs are not modified.

    Examples
    --------
    >>> import numpy as np
    >>> p, q = np.zeros((5, 3)), np.ones((5, 3))
    >>> pm, qm = measure(p, q, NoiseSpec(sigma=0.1), "outputs", np.random.default_rng(0))
    >>> bool((pm == p).all()), bool((qm != q).any())
    (True, True)
    """
    check_choice(noise_on, "noise_on", NOISE_TARGETS, "measure")
    p_meas = add_noise(p, spec, rng) if noise_on in ("inputs", "both") else np.array(p, float)
    q_meas = add_noise(q, spec, rng) if noise_on in ("outputs", "both") else np.array(q, float)
    return p_meas, q_meas


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the white Gaussian sensor noise of a simulated log.

    Per joint or one for all (:func:`rplik.simulate.simulate`, :func:`sensor_readings`).

    Parameters
    ----------
    position : float or array_like (3,)
        Added to the joint position before encoder quantisation, rad / m.
    velocity, acceleration : float or array_like (3,)
        Added to the logged joint velocities (rad/s, m/s) and accelerations (rad/s², m/s²).
    torque : float or array_like (3,)
        Added to the logged joint torque/forces, N·m / N.
    current : float or array_like (3,)
        Added to the logged motor currents, A.

    Examples
    --------
    >>> SensorNoise(current=0.05).current.tolist()
    [0.05, 0.05, 0.05]
    """

    position: Any = 0.0
    velocity: Any = 0.0
    acceleration: Any = 0.0
    torque: Any = 0.0
    current: Any = 0.0

    def __post_init__(self) -> None:
        for key in ("position", "velocity", "acceleration", "torque", "current"):
            val = np.asarray(getattr(self, key), dtype=float)
            # a scalar is one level for every joint (three, the RPP arm's, unless a longer
            # model reads it through per_joint); an array is one level per joint
            val = np.full(3, float(val)) if val.ndim == 0 else val.copy()
            val = as_finite_array(val, key, (None,), "SensorNoise")
            if np.any(val < 0):
                raise ParameterError(
                    f"The '{key}' parameter of SensorNoise must be non-negative. "
                    f"Got {val.tolist()} instead."
                )
            val.setflags(write=False)
            object.__setattr__(self, key, val)

    def as_dict(self) -> dict[str, list[float]]:
        """The standard deviations as plain lists (for a log's metadata)."""
        keys = ("position", "velocity", "acceleration", "torque", "current")
        return {key: getattr(self, key).tolist() for key in keys}


_NOISE_KEYS = ("position", "velocity", "acceleration", "torque", "current")


def per_joint(value: NDArray[np.float64], n_joints: int, name: str) -> NDArray[np.float64]:
    """One noise level per joint of a model of ``n_joints``: ``value`` itself, or its level repeated.

    A :class:`SensorNoise` built from a scalar holds that level three times; a model of another
    number of joints gets it on every joint. A per-joint array must match the joint count.

    Parameters
    ----------
    value : numpy.ndarray, shape (k,)
        A :class:`SensorNoise` field.
    n_joints : int
        The model's joint count.
    name : str
        The field's name, for the message.

    Returns
    -------
    numpy.ndarray, shape (n_joints,)

    Raises
    ------
    ShapeError
        If ``value`` holds different levels and not one per joint.

    Examples
    --------
    >>> per_joint(SensorNoise(position=1e-4).position, 7, "position").shape
    (7,)
    """
    if value.shape == (n_joints,):
        return value
    if value.size and np.all(value == value[0]):
        return np.full(n_joints, float(value[0]))
    raise ShapeError(
        f"The '{name}' noise levels must be one number or one per joint ({n_joints}). "
        f"Got {value.tolist()} instead."
    )


@dataclass(frozen=True)
class SensorReadings:
    """What the sensors of a simulated arm report; arrays ``(n, 3)``.

    Attributes
    ----------
    counts : numpy.ndarray of int64
        Encoder counts on the motor shafts.
    q, qd, qdd, tau, current : numpy.ndarray
        Positions from the counts (rad, m), velocities, accelerations, joint torque/forces
        (N·m, N) and motor currents (A), with the noise of :class:`SensorNoise`.

    Examples
    --------
    >>> z = np.zeros((2, 3))
    >>> SensorReadings(z.astype(np.int64), z, z, z, z, z).counts.dtype.name
    'int64'
    """

    counts: NDArray[np.int64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    tau: NDArray[np.float64]
    current: NDArray[np.float64]


def sensor_readings(
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    tau: NDArray[np.float64],
    current: NDArray[np.float64],
    resolutions: Sequence[EncoderResolution],
    noise: SensorNoise,
    rng: np.random.Generator,
) -> SensorReadings:
    """The sensor model of a simulated log: encoders after position noise, noisy signals.

    The noise is drawn from ``rng`` in a fixed order (position, velocity, acceleration, torque,
    current), each ``(n, 3)``, so a seed gives the same log. Positions are quantised to the
    encoders' counts and read back through ``resolutions``.

    Parameters
    ----------
    q, qd, qdd, tau, current : numpy.ndarray, shape (n, 3)
        True joint motion (rad, m; /s; /s²), joint torque/forces (N·m, N) and currents (A).
    resolutions : sequence of three EncoderResolution
        Encoder of each joint.
    noise : SensorNoise
        Standard deviations.
    rng : numpy.random.Generator
        The source of randomness.

    Returns
    -------
    SensorReadings

    Examples
    --------
    >>> from rplik.datasets import EncoderResolution
    >>> res = [EncoderResolution(counts_per_rev=1024, gear_ratio=1.0)] * 3
    >>> z = np.zeros((4, 3))
    >>> r = sensor_readings(z + 0.01, z, z, z, z, res, SensorNoise(), np.random.default_rng(0))
    >>> r.counts[0].tolist(), bool(np.allclose(r.q, 0.01, atol=2 * np.pi / 1024))
    ([2, 2, 2], True)
    """
    nj = q.shape[1]
    sd = {k: per_joint(getattr(noise, k), nj, f"noise.{k}") for k in _NOISE_KEYS}
    q_noisy = q + rng.standard_normal(q.shape) * sd["position"]
    counts = np.column_stack(
        [np.round(q_noisy[:, j] / res.si_per_count) for j, res in enumerate(resolutions)]
    ).astype(np.int64)
    q_meas = np.column_stack([res.to_si(counts[:, j]) for j, res in enumerate(resolutions)])
    qd_meas = qd + rng.standard_normal(q.shape) * sd["velocity"]
    qdd_meas = qdd + rng.standard_normal(q.shape) * sd["acceleration"]
    tau_meas = tau + rng.standard_normal(q.shape) * sd["torque"]
    i_meas = current + rng.standard_normal(q.shape) * sd["current"]
    return SensorReadings(counts, q_meas, qd_meas, qdd_meas, tau_meas, i_meas)
