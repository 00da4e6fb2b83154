"""The compiled kernels: every one releases the GIL and is cached; the step has one home."""

from __future__ import annotations

import inspect

from numba.core.registry import CPUDispatcher

from rplik.filters._kernels import bank, run, step


def _dispatchers():
    for module in (step, run, bank):
        for name, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == module.__name__:
                yield f"{module.__name__}.{name}", obj


def test_every_kernel_is_nogil_and_cached():
    found = dict(_dispatchers())
    assert {
        "rplik.filters._kernels.step.step_r1",
        "rplik.filters._kernels.bank.rls_bank_sse_r1",
    } <= set(found)
    for name, kernel in found.items():
        assert kernel.targetoptions.get("nogil") is True, name
        assert kernel._cache.__class__.__name__ != "NullCache", name


def test_the_update_is_written_once():
    """Only step.py updates P, but for the bank's lock-step form of it.

    Every kernel of run.py and the multi-row bank call step_r1 or step_rows; the one-row bank
    runs its filters side by side (SIMD over the filters) and writes the same operations over
    the filter index, held bit for bit to step_r1 by tests/filters/test_bank_lockstep.py.
    """
    for source in (inspect.getsource(run), inspect.getsource(bank.rls_bank_sse_rows.py_func)):
        assert "inv_lam - " not in source and "ki * G[1" not in source
        assert "inv_lam[w] - " not in source
    assert "inv_lam[w] - " in inspect.getsource(bank.rls_bank_sse_r1.py_func)
