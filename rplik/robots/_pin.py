"""Lazy access to Pinocchio, the rigid-body engine of :mod:`rplik.robots`.

Pinocchio (``pin`` on PyPI) is a dependency of the ``robots`` extra only, so that the
rest of rplik imports and works without it.
"""

from __future__ import annotations

from types import ModuleType

__all__ = ["require_pinocchio"]

_INSTALL_HINT = (
    "rplik.robots needs Pinocchio, which comes with the 'robots' extra: "
    "pip install 'rplik[robots]' (or pip install pin)."
)


def require_pinocchio() -> ModuleType:
    """Import and return :mod:`pinocchio`, or raise an ImportError naming the extra."""
    try:
        import pinocchio
    except ImportError as exc:  # tests/robots/test_without_pinocchio.py
        raise ImportError(_INSTALL_HINT) from exc
    return pinocchio
