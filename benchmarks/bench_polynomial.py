"""Speed of the recursive polynomial models beside their nearest Python peers, and of the C export.

    python benchmarks/bench_polynomial.py [--out benchmarks/results/polynomial.json] [--n 20000]

Three comparisons, each in one run on the same data, reported as ratios (best of repeats, after
a warm-up, so numba compile time is excluded):

1. the linear part: recursive ARX (RLS, λ = 1, P0 = 1000) on a simulated ARX(2, 2, 1) beside
   padasip's ``FilterRLS`` (the same λ and P0) fed the same lagged regressor: the whole record
   (``RecursiveARX.batch_filter``, which builds the regressor itself, against
   ``FilterRLS.run``) and sample by sample (``RecursiveARX.update`` against
   ``FilterRLS.predict`` + ``adapt``); the normalised gradient likewise (``method="nlms"``
   against ``FilterNLMS``);
2. ARMAX: rplik's ``armax`` (prediction error, scipy) and ``RecursiveARMAX`` (extended least
   squares, one pass) beside statsmodels' ``SARIMAX`` (exact maximum likelihood with the
   lagged ``y`` and ``u`` as regressors and an MA error: the same model) on a simulated
   ARMAX(2, 2, 1, 1);
3. the C99 of ``rplik export-c`` (compiled here with ``cc -O2 -ffp-contract=off``, timed by
   its example ``main -t``) beside the Python ``update()`` it mirrors, on the same 10⁵
   samples: ``RecursiveLeastSquares.update`` (M = 4) and ``RecursiveARX.update`` (2, 2, 1).
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rplik.filters import RecursiveLeastSquares
from rplik.polynomial import (
    PolynomialOrders,
    RecursiveARMAX,
    RecursiveARX,
    armax,
    export_c,
)
from rplik.polynomial.regressors import lagged_regressor


def best_time(fn, repeats: int = 3, min_total: float = 0.25) -> float:
    """Best wall-clock time of ``fn`` over at least ``repeats`` runs and ``min_total`` seconds."""
    fn()
    times: list[float] = []
    while len(times) < repeats or sum(times) < min_total:
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def arx_data(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    u = rng.normal(size=n)
    den = [1.0, -1.5, 0.7]
    y = lfilter([0.0, 1.0, 0.5], den, u) + lfilter([1.0], den, 0.1 * rng.normal(size=n))
    return y, u


def _compare_linear(method: str, make_peer, y, u, Phi) -> dict:
    """rplik's RecursiveARX(method) beside a padasip filter on the same lagged regressor."""
    options = {"mu": 0.5, "bias": 1e-3} if method == "nlms" else None
    model = RecursiveARX(2, 2, 1, method=method, options=options)
    m = 2000  # per-sample loops: a slice (both are Python loops)

    def ours_batch():
        model.reset()
        model.batch_filter(y, u)

    def peer_batch():
        make_peer().run(y, Phi)

    def ours_update():
        model.reset()
        for t in range(m):
            model.update(float(y[t]), float(u[t]))

    def peer_update():
        f = make_peer()
        for t in range(m):
            f.predict(Phi[t])
            f.adapt(y[t], Phi[t])

    tb, pb = best_time(ours_batch), best_time(peer_batch)
    tu, pu = best_time(ours_update) / m, best_time(peer_update) / m
    model.reset()
    model.batch_filter(y, u)
    f = make_peer()
    f.run(y, Phi)
    return {
        "rplik_batch_s": tb, "padasip_run_s": pb, "batch_ratio": pb / tb,
        "rplik_update_us": tu * 1e6, "padasip_update_us": pu * 1e6, "update_ratio": pu / tu,
        # the same estimates (a check, not a timing)
        "max_abs_difference_of_final_theta": float(np.abs(model.x - f.w).max()),
    }  # fmt: skip


def bench_linear(n: int) -> dict:
    import padasip as pa

    y, u = arx_data(n)
    Phi = lagged_regressor(PolynomialOrders("arx", na=2, nb=2, nk=1), y, u)
    return {
        "n": n,
        "rls": _compare_linear(
            "rls", lambda: pa.filters.FilterRLS(4, mu=1.0, eps=1e-3, w="zeros"), y, u, Phi
        ),
        "nlms": _compare_linear(
            "nlms", lambda: pa.filters.FilterNLMS(4, mu=0.5, eps=1e-3, w="zeros"), y, u, Phi
        ),
    }


def bench_armax(n: int) -> dict:
    from statsmodels.tsa.statespace.sarimax import SARIMAX

    rng = np.random.default_rng(1)
    u, e = rng.normal(size=n), 0.2 * rng.normal(size=n)
    den = [1.0, -1.5, 0.7]
    y = lfilter([0.0, 1.0, 0.5], den, u) + lfilter([1.0, 0.5], den, e)
    X = lagged_regressor(PolynomialOrders("arx", na=2, nb=2, nk=1), y, u)[2:]

    def sarimax():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return SARIMAX(y[2:], exog=X, order=(0, 0, 1), trend="n").fit(disp=False)

    def batch():
        return armax(y, u, na=2, nb=2, nc=1, nk=1)

    rec = RecursiveARMAX(2, 2, 1, 1)

    def recursive():
        rec.reset()
        rec.batch_filter(y, u)

    ts = best_time(sarimax, repeats=1, min_total=0.0)
    tb = best_time(batch, repeats=3, min_total=0.0)
    tr = best_time(recursive, repeats=3, min_total=0.0)
    res, m = sarimax(), batch()
    return {
        "n": n,
        "sarimax_s": ts, "rplik_armax_s": tb, "rplik_recursive_s": tr,
        "armax_ratio": ts / tb, "recursive_ratio": ts / tr,
        "max_parameter_difference_in_sigma": float(
            np.max(np.abs(res.params[:5] - m.parameters) / m.std)
        ),
    }  # fmt: skip


def bench_c(n: int) -> dict:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return {"skipped": "no C compiler"}
    rng = np.random.default_rng(2)
    H = rng.normal(size=(n, 4))
    z = H @ np.array([1.0, 2.0, 3.0, 4.0]) + 0.1 * rng.normal(size=n)
    y, u = arx_data(n, seed=3)
    out: dict = {"n": n, "compiler": subprocess.run([cc, "--version"], capture_output=True,
                                                     text=True).stdout.splitlines()[0]}  # fmt: skip
    cases = (
        ("rls", {"dim": 4, "lam": 0.99, "max_trace": 50.0}, np.column_stack([z, H]),
         lambda: RecursiveLeastSquares(4, lam=0.99, max_trace=50.0),
         lambda est: [est.update(z[k], H[k]) for k in range(n)]),
        ("arx", {"na": 2, "nb": 2, "nk": 1, "lam": 0.99, "max_trace": 50.0},
         np.column_stack([y, u]),
         lambda: RecursiveARX(2, 2, 1, lam=0.99, max_trace=50.0),
         lambda est: [est.update(float(y[k]), float(u[k])) for k in range(n)]),
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        for name, settings, rows, make, loop in cases:
            folder = Path(tmp) / name
            paths = export_c(name, folder, **settings)
            exe = folder / "example"
            subprocess.run([cc, "-std=c99", "-O2", "-ffp-contract=off", "-o", str(exe),
                            "main.c", paths[1].name], cwd=folder, check=True)  # fmt: skip
            text = "\n".join(" ".join(repr(v) for v in r) for r in rows.tolist())
            best = np.inf
            for _ in range(3):
                run = subprocess.run([str(exe), "-t", "20"], input=text, capture_output=True,
                                     text=True, check=True)  # fmt: skip
                best = min(best, float(re.match(r"([0-9.e+-]+) ns", run.stdout).group(1)))
            est = make()
            loop(est)  # warm-up
            t0 = time.perf_counter()
            est = make()
            loop(est)
            py = (time.perf_counter() - t0) / n * 1e9
            out[name] = {"c_ns_per_update": best, "python_update_ns": py, "ratio": py / best}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(Path(__file__).with_name("results") / "polynomial.json"))
    ap.add_argument("--n", type=int, default=20000, help="samples of the linear comparison")
    args = ap.parse_args()
    results = {
        "machine": {"python": platform.python_version(), "processor": platform.processor()},
        "linear_vs_padasip": bench_linear(args.n),
        "armax_vs_sarimax": bench_armax(2000),
        "c_vs_update": bench_c(100_000),
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2))
    lin = results["linear_vs_padasip"]
    print(
        f"linear part, ARX(2, 2, 1), n = {lin['n']}: rplik / padasip (times padasip takes longer)"
    )
    for name in ("rls", "nlms"):
        r = lin[name]
        print(f"  {name:5s} whole record {r['rplik_batch_s'] * 1e3:8.2f} ms vs {r['padasip_run_s'] * 1e3:8.2f} ms"
              f"  x{r['batch_ratio']:6.1f} | update {r['rplik_update_us']:6.1f} us vs "
              f"{r['padasip_update_us']:6.1f} us  x{r['update_ratio']:5.2f} | same theta to "
              f"{r['max_abs_difference_of_final_theta']:.1e}")  # fmt: skip
    a = results["armax_vs_sarimax"]
    print(f"ARMAX(2, 2, 1, 1), n = {a['n']}: SARIMAX fit {a['sarimax_s']:.2f} s; rplik armax "
          f"{a['rplik_armax_s']:.3f} s (x{a['armax_ratio']:.1f}), RecursiveARMAX "
          f"{a['rplik_recursive_s']:.3f} s (x{a['recursive_ratio']:.1f}); parameters agree to "
          f"{a['max_parameter_difference_in_sigma']:.2f} sigma")  # fmt: skip
    c = results["c_vs_update"]
    if "skipped" in c:
        print(f"C export: {c['skipped']}")
    else:
        for name in ("rls", "arx"):
            r = c[name]
            print(f"C export {name}: {r['c_ns_per_update']:.1f} ns per update vs Python update() "
                  f"{r['python_update_ns']:.0f} ns: x{r['ratio']:.0f} ({c['compiler']})")  # fmt: skip
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
