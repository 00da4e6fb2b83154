"""Read-only hyper-parameters with an atomic ``set_params``: the scikit-learn contract.

An estimator declares each constructor argument as a :class:`HyperParameter` class attribute
and derives from :class:`HyperParameters`. Reading ``est.lam`` gives the value as the user
passed it; assigning ``est.lam = 0.5`` raises an ``AttributeError`` that points to
``set_params``, which re-validates the new combination and leaves the object untouched when it
is refused. Values the estimator learns or tunes end with an underscore (``P0_``, ``lam_``) and
are never written into a hyper-parameter.

Why read-only rather than re-validated on assignment: several parameters are only valid
together (``P0`` must match ``dim_x``; ``x0`` the layout of ``dim_z`` and
``shared_regressor``), so one assignment at a time would refuse a consistent change made in
two steps; ``set_params(dim_x=3, P0=[1, 1, 1])`` checks the combination once.

How a class uses it::

    class MyFilter(HyperParameters):
        dim_x = HyperParameter()
        lam = HyperParameter()

        def __init__(self, dim_x, *, lam=1.0):
            self._init_params(dim_x=dim_x, lam=lam)  # validates through _apply_params

        def _apply_params(self, changed):  # validate everything, then build derived state
            ...

Examples
--------
>>> from rplik.filters import RecursiveLeastSquares
>>> rls = RecursiveLeastSquares(dim_x=2, lam=0.99)
>>> try:
...     rls.lam = 0.5
... except AttributeError as exc:
...     print(exc)
The 'lam' parameter of RecursiveLeastSquares is read-only; use set_params(lam=...).
>>> rls.set_params(lam=0.95).lam
0.95
"""

from __future__ import annotations

from typing import Any, TypeVar

from rplik.exceptions import ParameterError

__all__ = ["HyperParameter", "HyperParameters", "check_bool"]

_Self = TypeVar("_Self", bound="HyperParameters")


class HyperParameter:
    """A read-only constructor argument, stored unchanged in the owner's ``_hyper`` dict.

    Parameters
    ----------
    doc : str, optional
        One line shown by ``help()`` on the class attribute.
    """

    def __init__(self, doc: str = "") -> None:
        self.__doc__ = doc or "Hyper-parameter (read-only; change it with set_params)."
        self.name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, objtype: type | None = None) -> Any:
        if obj is None:
            return self
        return obj._hyper[self.name]

    def __set__(self, obj: Any, value: Any) -> None:
        raise AttributeError(
            f"The '{self.name}' parameter of {type(obj).__name__} is read-only; "
            f"use set_params({self.name}=...)."
        )

    def __delete__(self, obj: Any) -> None:
        self.__set__(obj, None)


class HyperParameters:
    """Mixin: ``get_params``, atomic ``set_params`` and the declared parameter names.

    Subclasses implement ``_apply_params(changed)``: validate the values in ``self._hyper``
    and rebuild what derives from them, raising before any derived attribute is assigned or
    accepting that :meth:`set_params` restores the previous values and calls it again.
    """

    __slots__ = ()  # subclasses keep or drop __dict__ as they choose

    _hyper: dict[str, Any]

    @classmethod
    def _param_names(cls) -> tuple[str, ...]:
        """Names of the declared hyper-parameters, base classes' first, in declaration order.

        Computed once per class (every ``set_params`` asks, and a forgetting profile calls
        ``set_params`` once per sample).
        """
        cached = cls.__dict__.get("_param_names_cache")
        if cached is not None:
            return cached
        names: list[str] = []
        for klass in reversed(cls.__mro__):
            for key, value in vars(klass).items():
                if isinstance(value, HyperParameter) and key not in names:
                    names.append(key)
        type.__setattr__(cls, "_param_names_cache", tuple(names))
        return tuple(names)

    def _init_params(self, **params: Any) -> None:
        """Store the constructor's arguments and validate them (from ``__init__``)."""
        missing = set(self._param_names()) - set(params)
        if missing:  # a programming error of the subclass, not of the user
            raise TypeError(f"{type(self).__name__} did not pass {sorted(missing)}")
        object.__setattr__(self, "_hyper", dict(params))
        self._apply_params(frozenset(params))

    def _apply_params(self, changed: frozenset[str]) -> None:
        """Validate ``self._hyper`` and rebuild the derived state (subclasses override)."""
        raise NotImplementedError

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Return the hyper-parameters, unchanged, by name (``deep`` is accepted and ignored).

        Returns
        -------
        dict
            ``{name: value}`` in the constructor's order; ``type(est)(**est.get_params())``
            builds an unfitted copy.
        """
        return {name: self._hyper[name] for name in self._param_names()}

    def set_params(self: _Self, **params: Any) -> _Self:
        """Change hyper-parameters, re-validated together; the object is untouched on error.

        Parameters
        ----------
        **params
            New values by name (see :meth:`get_params`).

        Returns
        -------
        self

        Raises
        ------
        ParameterError
            If a name is not a hyper-parameter of this class, or a value (or the combination)
            is invalid; the error names the argument.
        """
        names = self._param_names()
        unknown = [k for k in params if k not in names]
        if unknown:
            raise ParameterError(
                f"{type(self).__name__}.set_params got unknown parameter(s) {unknown}; "
                f"valid ones are {list(names)}."
            )
        if not params:
            return self
        old = self._hyper
        object.__setattr__(self, "_hyper", {**old, **params})
        try:
            self._apply_params(frozenset(params))
        except BaseException:
            object.__setattr__(self, "_hyper", old)
            self._restore_params(frozenset(params))
            raise
        return self

    def _restore_params(self, changed: frozenset[str]) -> None:
        """Rebuild the derived state from the restored values after a refused ``set_params``.

        The default re-runs ``_apply_params``, which succeeded with these values before.
        """
        self._apply_params(changed)


def check_bool(value: Any, name: str, owner: str) -> bool:
    """``value`` if it is a bool (or numpy bool), else a ParameterError naming ``name``.

    Examples
    --------
    >>> check_bool(True, "enable_adaptation", "RecursiveLeastSquares")
    True
    >>> check_bool(1, "enable_adaptation", "RecursiveLeastSquares")
    Traceback (most recent call last):
        ...
    rplik.exceptions.ParameterError: The 'enable_adaptation' parameter of RecursiveLeastSquares must be a bool. Got 1 instead.
    """
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise ParameterError(
        f"The '{name}' parameter of {owner} must be a bool. Got {value!r} instead."
    )
