"""Shift registers of past signal values, newest first, kept in one flat vector.

A recursive polynomial model remembers a few past samples of each signal it filters (``y``,
``u``, the residuals, the filtered regressors). :class:`Registers` keeps them all in one
vector, so that the whole memory of a model is one array: it is what the python-control block
carries as its state (:func:`rplik.polynomial.polynomial_system`), and a copy is a copy of one
array.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["Registers"]


class Registers:
    """Named shift registers over one vector; ``reg["y"][0]`` is the newest value (``y(t-1)``).

    Parameters
    ----------
    lengths : dict of str to int
        Register names and their lengths (0 is allowed: nothing is kept).
    vector : numpy.ndarray, optional
        The storage, ``(sum(lengths),)``; a new zero vector by default. Given, it is used as
        it is (not copied), so a model's memory can be read from a state vector.

    Attributes
    ----------
    vector : numpy.ndarray
        Every register, one after the other, in the order of ``lengths``.

    Examples
    --------
    >>> reg = Registers({"y": 2, "u": 1})
    >>> reg.push("y", 1.0); reg.push("y", 2.0); reg.push("u", 5.0)
    >>> reg["y"].tolist(), reg.vector.tolist()
    ([2.0, 1.0], [2.0, 1.0, 5.0])
    """

    __slots__ = ("_slices", "lengths", "vector")

    def __init__(self, lengths: dict[str, int], vector: NDArray[np.float64] | None = None) -> None:
        self.lengths = dict(lengths)
        self._slices: dict[str, slice] = {}
        start = 0
        for name, n in self.lengths.items():
            self._slices[name] = slice(start, start + n)
            start += n
        self.vector = np.zeros(start) if vector is None else vector

    @property
    def size(self) -> int:
        """Total number of values kept."""
        return int(self.vector.shape[0])

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.vector[self._slices[name]]

    def push(self, name: str, value: float) -> None:
        """Shift register ``name`` by one sample and store ``value`` as its newest entry.

        Parameters
        ----------
        name : str
            Register name.
        value : float
            The new sample.
        """
        sl = self._slices[name]
        if sl.stop > sl.start:
            view = self.vector[sl]
            view[1:] = view[:-1].copy()
            view[0] = value

    def clear(self) -> None:
        """Set every register to zero (the model at rest)."""
        self.vector[:] = 0.0

    def copy(self) -> Registers:
        """An independent copy.

        Returns
        -------
        Registers
        """
        return Registers(self.lengths, self.vector.copy())

    def __deepcopy__(self, memo: dict) -> Registers:
        return self.copy()
