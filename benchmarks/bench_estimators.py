"""Throughput of rplik's estimators side by side with their peers, in one run, as ratios.

    python benchmarks/bench_estimators.py [--out benchmarks/results/estimators.json] [--quick]

Every figure is the best of at least a few repeats and a quarter of a second of runs
(wall-clock, after a warm-up so numba compile time is excluded). Ratios compare runs made in
the same process on the same data, so they hold on a loaded machine better than the absolute
times do.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from rplik.filters import PredictionCost, PSOTunedRLS, RecursiveLeastSquares, SquareRootRLS


def best_time(fn, repeats: int = 3, min_total: float = 0.25) -> float:
    """Best wall-clock time of ``fn`` over at least ``repeats`` runs and ``min_total`` seconds.

    The same rule for every method: a fast one gets more runs (as ``timeit``'s autorange
    does), so its best is as close to its noise-free time as a slow one's is.
    """
    fn()  # warm-up (JIT, caches)
    times: list[float] = []
    while len(times) < repeats or sum(times) < min_total:
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def make_data(n: int, M: int, q: int = 1, seed: int = 0):
    g = np.random.default_rng(seed)
    Hs = g.normal(size=(n, M))
    zs = Hs @ g.normal(size=(M, q)) + 0.1 * g.normal(size=(n, q))
    return zs, Hs


def numpy_loop(zs, Hs, P0=1e3):
    n, M = Hs.shape
    x = np.zeros(M)
    P = P0 * np.eye(M)
    for k in range(n):
        h = Hs[k]
        Ph = P @ h
        K = Ph / (1.0 + h @ Ph)
        x = x + K * (zs[k] - h @ x)
        P = P - np.outer(K, Ph)
    return x


def filterpy_rls(zs, Hs, P0=1e3):
    from filterpy.kalman import KalmanFilter

    n, M = Hs.shape
    kf = KalmanFilter(dim_x=M, dim_z=1)
    kf.P = P0 * np.eye(M)
    kf.Q = np.zeros((M, M))
    kf.R = np.eye(1)
    for k in range(n):
        kf.predict()
        kf.update(zs[k], H=Hs[k : k + 1])
    return kf.x


def padasip_rls(zs, Hs):
    import padasip as pa

    f = pa.filters.FilterRLS(Hs.shape[1], mu=1.0, w="zeros")
    f.run(zs, Hs)
    return f.w


def statsmodels_rls(zs, Hs):
    from statsmodels.regression.recursive_ls import RecursiveLS

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return RecursiveLS(zs, Hs).filter().params


def bench_batch(n: int, M: int, repeats: int) -> dict:
    zs, Hs = make_data(n, M)
    z1 = zs[:, 0]
    rls = RecursiveLeastSquares(M, P0=1e3)

    def ours():
        rls.reset()
        rls.batch_filter(z1, Hs)

    def ours_with_cov():
        rls.reset()
        rls.batch_filter(z1, Hs, store_covariance=True)

    slow_n = min(n, 2000)  # pure-Python peers are timed on fewer samples and scaled
    scale = n / slow_n
    t = {
        "rplik RecursiveLeastSquares.batch_filter": best_time(ours, repeats),
        "rplik batch_filter(store_covariance=True)": best_time(ours_with_cov, repeats),
        "statsmodels RecursiveLS.filter": best_time(lambda: statsmodels_rls(z1, Hs), repeats),
        "numpy.linalg.lstsq (batch, not recursive)": best_time(
            lambda: np.linalg.lstsq(Hs, z1, rcond=None), repeats
        ),
        "padasip FilterRLS.run": scale
        * best_time(lambda: padasip_rls(z1[:slow_n], Hs[:slow_n]), 1),
        "filterpy KalmanFilter as RLS": scale
        * best_time(lambda: filterpy_rls(z1[:slow_n], Hs[:slow_n]), 1),
        "numpy loop": scale * best_time(lambda: numpy_loop(z1[:slow_n], Hs[:slow_n]), 1),
    }
    ref = t["rplik RecursiveLeastSquares.batch_filter"]
    return {
        "n": n,
        "M": M,
        "seconds": t,
        "throughput_samples_per_s": {k: n / v for k, v in t.items()},
        "speedup_of_rplik_vs": {k: v / ref for k, v in t.items()},
    }


def bench_layouts(n: int, repeats: int) -> dict:
    """The two multi-output shapes, each against statsmodels fed the same information.

    Several rows per sample (``tau = Y pi``, identify_rpp's 3 joints x 14 parameters): one
    ``batch_filter`` over ``(n, 3, 14)`` against statsmodels on the ``3n`` stacked rows (the
    same estimate at lambda = 1). Several outputs sharing one regressor row (the paper's three
    joints, ``M = 4``): one ``batch_filter`` with one shared P against three statsmodels runs.
    """
    g = np.random.default_rng(3)
    H3 = g.normal(size=(n, 3, 14))
    z3 = H3 @ g.normal(size=14) + 0.1 * g.normal(size=(n, 3))
    rows = RecursiveLeastSquares(14, 3, P0=1e3)
    Hs4 = g.normal(size=(n, 4))
    z4 = Hs4 @ g.normal(size=(4, 3)) + 0.1 * g.normal(size=(n, 3))
    shared = RecursiveLeastSquares(4, 3, P0=1e3, shared_regressor=True)

    def rows_ours():
        rows.reset()
        rows.batch_filter(z3, H3)

    def shared_ours():
        shared.reset()
        shared.batch_filter(z4, Hs4)

    t = {
        "rows: rplik batch_filter (n, 3, 14)": best_time(rows_ours, repeats),
        "rows: statsmodels on 3n stacked rows": best_time(
            lambda: statsmodels_rls(z3.reshape(-1), H3.reshape(-1, 14)), repeats
        ),
        "shared: rplik batch_filter, 3 outputs": best_time(shared_ours, repeats),
        "shared: statsmodels, 3 runs": best_time(
            lambda: [statsmodels_rls(z4[:, j], Hs4) for j in range(3)], repeats
        ),
    }
    return {
        "n": n,
        "seconds": t,
        "speedup_rows": t["rows: statsmodels on 3n stacked rows"]
        / t["rows: rplik batch_filter (n, 3, 14)"],
        "speedup_shared": t["shared: statsmodels, 3 runs"]
        / t["shared: rplik batch_filter, 3 outputs"],
    }


def _bare_rls_loop(M: int):
    """The same recursion as a bare compiled loop: ``x`` and ``P`` only, no histories.

    ``M`` is a compile-time constant (a closure variable), so numba unrolls the loops as
    rplik's kernels do with their static sizes: the strongest bare loop, not a strawman.
    """
    from numba import njit

    @njit(cache=False, error_model="numpy")
    def loop(X, P, zs, Hs, G):
        n = Hs.shape[0]
        for k in range(n):
            s = 1.0
            for i in range(M):
                a = 0.0
                for j in range(M):
                    a += P[i, j] * Hs[k, j]
                G[i] = a
                s += Hs[k, i] * a
            e = zs[k]
            for j in range(M):
                e -= Hs[k, j] * X[j]
            inv = 1.0 / s
            for i in range(M):
                X[i] += G[i] * inv * e
            for i in range(M):
                gi = G[i] * inv
                for j in range(i, M):
                    v = P[i, j] - gi * G[j]
                    P[i, j] = v
                    P[j, i] = v
        return X

    return loop


def bench_histories(n: int, M: int, repeats: int) -> dict:
    """``batch_filter`` (histories of x, K, y, S kept, a FilterResult) against a bare loop.

    The bare loop is the recursion alone, compiled by numba, writing nothing per sample: the
    ceiling of any recursive estimator that keeps its history. The ratio is its time over
    ``batch_filter``'s (1 would mean the histories, checks and result object cost nothing).
    """
    zs, Hs = make_data(n, M)
    z1 = np.ascontiguousarray(zs[:, 0])
    loop = _bare_rls_loop(M)
    G = np.empty(M)
    rls = RecursiveLeastSquares(M, P0=1e3)

    def bare():
        loop(np.zeros(M), 1e3 * np.eye(M), z1, Hs, G)

    def ours():
        rls.reset()
        rls.batch_filter(z1, Hs)

    x_bare = loop(np.zeros(M), 1e3 * np.eye(M), z1, Hs, G)
    ours()
    assert np.allclose(rls.x, x_bare, rtol=1e-9, atol=1e-12)  # the same recursion
    t = {
        "bare compiled loop": best_time(bare, repeats),
        "rplik batch_filter": best_time(ours, repeats),
    }
    return {
        "n": n,
        "M": M,
        "seconds": t,
        "ratio": t["bare compiled loop"] / t["rplik batch_filter"],
    }


def bench_cold_update() -> dict:
    """The first ``RecursiveLeastSquares(4).update()`` in a fresh process, empty numba cache."""
    import tempfile

    from bench_coldstart import ROOT, SNIPPETS, run_snippet

    with tempfile.TemporaryDirectory() as cache:
        cold = run_snippet(ROOT, SNIPPETS["update M=4"][1], cache)
        warm = run_snippet(ROOT, SNIPPETS["update M=4"][1], cache)
    return {"cold": cold, "warm": warm}


def bench_update(M: int, n_calls: int) -> dict:
    from filterpy.kalman import KalmanFilter

    zs, Hs = make_data(n_calls, M)
    z1 = zs[:, 0]
    rows = [Hs[k] for k in range(n_calls)]
    rows_fp = [Hs[k : k + 1] for k in range(n_calls)]
    rls = RecursiveLeastSquares(M, P0=1e3)

    def ours():
        rls.reset()
        for k in range(n_calls):
            rls.update(z1[k], rows[k])

    def fp():
        kf = KalmanFilter(dim_x=M, dim_z=1)
        kf.P *= 1e3
        kf.Q = np.zeros((M, M))
        for k in range(n_calls):
            kf.predict()
            kf.update(z1[k], H=rows_fp[k])

    t_ours = best_time(ours, 3) / n_calls
    t_fp = best_time(fp, 3) / n_calls
    return {
        "M": M,
        "us_per_call": {"rplik update()": 1e6 * t_ours, "filterpy predict()+update()": 1e6 * t_fp},
        "speedup": t_fp / t_ours,
    }


def bench_swarm(n: int, M: int, n_particles: int) -> dict:
    from filterpy.kalman import KalmanFilter

    zs, Hs = make_data(n, M)
    z1 = zs[:, 0]
    g = np.random.default_rng(1)
    P0s = g.uniform(0.01, 50.0, size=(n_particles, M))
    cost = PredictionCost(z1, Hs, M, 1, False)
    t_bank = best_time(lambda: cost(P0s, np.ones(n_particles)), 3)

    slow_n = min(n, 1000)
    sst = np.sum((z1[:slow_n] - z1[:slow_n].mean()) ** 2)

    def separate():
        out = []
        for b in range(n_particles):
            kf = KalmanFilter(dim_x=M, dim_z=1)
            kf.P = np.diag(P0s[b])
            kf.Q = np.zeros((M, M))
            sse = 0.0
            for k in range(slow_n):
                kf.predict()
                kf.update(z1[k], H=Hs[k : k + 1])
                sse += float(kf.y[0, 0]) ** 2
            out.append(sse / sst)
        return out

    t_sep = (n / slow_n) * best_time(separate, 1)
    return {
        "n": n,
        "M": M,
        "n_particles": n_particles,
        "seconds": {"rplik bank (one call)": t_bank, "separate filterpy filters": t_sep},
        "speedup": t_sep / t_bank,
    }


def bench_paper_preset(n: int) -> dict:
    g = np.random.default_rng(2)
    t = np.linspace(0.0, 8.0 * np.pi, n)
    pos = np.column_stack([0.4 * np.cos(t), 0.4 * np.sin(t), 0.3 + 0.01 * t])
    Hs = np.column_stack([pos, np.ones(n)])
    zs = Hs @ g.normal(size=(4, 3)) + 0.05 * g.normal(size=(n, 3))
    est = PSOTunedRLS(4, 3, shared_regressor=True, preset="paper", seed=0)
    est.tune(zs[:200], Hs[:200])  # warm-up
    t0 = time.perf_counter()
    res = est.tune(zs, Hs)
    dt = time.perf_counter() - t0
    return {
        "n": n,
        "filters_run": int(res.n_evaluations),
        "seconds": dt,
        "paper_seconds": 37.585912,
        "best_cost": res.best_cost,
    }


def bench_second_generation(n: int, M: int, reps: int) -> dict:
    """Issue 13's methods against their peers, per sample, in one run (self-contained).

    Random-walk Kalman vs filterpy's ``KalmanFilter`` (F = I), NLMS / LMS vs padasip's
    ``FilterNLMS`` / ``FilterLMS``, the sliding window vs ``numpy.linalg.lstsq`` over the last
    ``L`` rows at every sample, and directional forgetting vs rplik's own RLS kernel (its
    cost relative to the fast default). The Python-loop peers run on fewer samples; every
    figure is a throughput (samples/s), every ratio rplik's over the peer's.
    """
    import padasip as pa
    from filterpy.kalman import KalmanFilter

    from rplik.filters import (
        DirectionalForgettingRLS,
        GradientEstimator,
        NormalizedGradient,
        RandomWalkKalman,
        SlidingWindowLS,
    )

    zs, Hs = make_data(n, M, seed=3)
    z1 = zs[:, 0]
    n_peer = min(n, 2000)
    zp, Hp = z1[:n_peer], Hs[:n_peer]
    L = 50

    def filterpy_kf():
        kf = KalmanFilter(dim_x=M, dim_z=1)
        kf.P = 1e3 * np.eye(M)
        kf.Q = 1e-6 * np.eye(M)
        kf.R = np.eye(1)
        for k in range(n_peer):
            kf.predict()
            kf.update(zp[k], H=Hp[k : k + 1])

    def lstsq_window():
        for k in range(M, n_peer):
            a = max(0, k - L + 1)
            np.linalg.lstsq(Hp[a : k + 1], zp[a : k + 1], rcond=None)

    rplik = {
        "kf": lambda: RandomWalkKalman(M, Q=1e-6, R=1.0).batch_filter(z1, Hs),
        "nlms": lambda: NormalizedGradient(M, mu=0.5).batch_filter(z1, Hs),
        "lms": lambda: GradientEstimator(M, mu=0.01).batch_filter(z1, Hs),
        "window": lambda: SlidingWindowLS(M, window=L).batch_filter(z1, Hs),
        "rls-df": lambda: DirectionalForgettingRLS(M, lam=0.98).batch_filter(z1, Hs),
        "rls": lambda: RecursiveLeastSquares(M, lam=0.98).batch_filter(z1, Hs),
    }
    peers = [  # (rplik method, peer, peer run, samples the peer run filters)
        ("kf", "filterpy KalmanFilter (F = I)", filterpy_kf, n_peer),
        (
            "nlms",
            "padasip FilterNLMS",
            lambda: pa.filters.FilterNLMS(M, mu=0.5, w="zeros").run(zp, Hp),
            n_peer,
        ),
        (
            "lms",
            "padasip FilterLMS",
            lambda: pa.filters.FilterLMS(M, mu=0.01, w="zeros").run(zp, Hp),
            n_peer,
        ),
        ("window", f"numpy lstsq over the last {L} rows", lstsq_window, n_peer - M),
        (
            "rls-df",
            "padasip FilterRLS (mu=0.98)",
            lambda: pa.filters.FilterRLS(M, mu=0.98, w="zeros").run(zp, Hp),
            n_peer,
        ),
        ("rls-df", "rplik RecursiveLeastSquares (lam=0.98)", rplik["rls"], n),
    ]
    tp = {name: n / best_time(fn, reps) for name, fn in rplik.items()}
    out: dict = {"n": n, "M": M, "window": L, "rplik_samples_per_s": tp, "vs": []}
    for name, label, fn, count in peers:
        peer_tp = count / best_time(fn, reps)
        out["vs"].append(
            {
                "method": name,
                "peer": label,
                "peer_samples_per_s": peer_tp,
                "ratio": tp[name] / peer_tp,
            }
        )
    return out


def bench_sqrt(n: int, repeats: int) -> dict:
    """Square-root RLS (Carlson factor, issue 13) against the fast RLS kernel and statsmodels.

    Same data, one process: ``SquareRootRLS.batch_filter`` with ``P0=1e3`` and with
    ``P0="diffuse"``, ``RecursiveLeastSquares.batch_filter`` (explicit P), and statsmodels'
    ``RecursiveLS`` (exact diffuse Kalman filter), at M = 4 and M = 20. Ratios are
    ``time(other) / time(SquareRootRLS)``: below 1 the other is faster.
    """
    return {"n": n, **{f"M{M}": _bench_sqrt_one(n, M, repeats) for M in (4, 20)}}


def _bench_sqrt_one(n: int, M: int, repeats: int) -> dict:
    zs, Hs = make_data(n, M)
    z1 = zs[:, 0]

    def runner(est):
        def run():
            est.reset()
            est.batch_filter(z1, Hs)

        return run

    t = {
        "rplik SquareRootRLS.batch_filter": best_time(runner(SquareRootRLS(M, P0=1e3)), repeats),
        "rplik SquareRootRLS(P0='diffuse')": best_time(
            runner(SquareRootRLS(M, P0="diffuse")), repeats
        ),
        "rplik RecursiveLeastSquares.batch_filter": best_time(
            runner(RecursiveLeastSquares(M, P0=1e3)), repeats
        ),
        "statsmodels RecursiveLS.filter": best_time(lambda: statsmodels_rls(z1, Hs), repeats),
    }
    ref = t["rplik SquareRootRLS.batch_filter"]
    return {"seconds": t, "time_ratio_vs_sqrt": {k: v / ref for k, v in t.items()}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).with_name("results") / "estimators.json"))
    ap.add_argument("--quick", action="store_true", help="smaller sizes (smoke test)")
    args = ap.parse_args(argv)
    n = 2000 if args.quick else 20000
    reps = 1 if args.quick else 5
    results = {
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "numpy": np.__version__,
        },
        "batch_filter_M4": bench_batch(n, 4, reps),
        "batch_filter_M20": bench_batch(n, 20, reps),
        "layouts": bench_layouts(n, reps),
        "update_M4": bench_update(4, 2000 if args.quick else 20000),
        "histories_M4": bench_histories(n, 4, reps),
        "cold_update_M4": bench_cold_update(),
        "swarm_60": bench_swarm(n, 4, 60),
        "paper_preset": bench_paper_preset(n),
        "second_generation_M4": bench_second_generation(n, 4, reps),
        "second_generation_M20": bench_second_generation(n, 20, reps),
        "sqrt_rls": bench_sqrt(n, reps),
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2))
    for key in ("batch_filter_M4", "batch_filter_M20"):
        r = results[key]
        print(f"\n{key}: n={r['n']}, M={r['M']}")
        print(f"  {'method':46s} {'samples/s':>12s} {'rplik is x faster':>18s}")
        for name, tp in r["throughput_samples_per_s"].items():
            print(f"  {name:46s} {tp:12.3g} {r['speedup_of_rplik_vs'][name]:18.1f}")
    lay = results["layouts"]
    print(f"\nmulti-output layouts, n={lay['n']}:")
    for name, sec in lay["seconds"].items():
        print(f"  {name:46s} {1e3 * sec:9.2f} ms")
    print(
        f"  rplik is {lay['speedup_rows']:.1f}x (rows) and {lay['speedup_shared']:.1f}x "
        "(shared regressor) faster"
    )
    u = results["update_M4"]
    print(f"\nupdate() M=4: {u['us_per_call']}  speedup vs filterpy {u['speedup']:.1f}x")
    h = results["histories_M4"]
    print(
        f"batch_filter with histories vs a bare compiled loop, M=4, n={h['n']}: "
        f"{h['seconds']}  ratio {h['ratio']:.2f}"
    )
    c = results["cold_update_M4"]
    print(
        f"first update() M=4, fresh process: empty cache {c['cold']['first_call_s']:.2f} s "
        f"({c['cold']['first_call_cpu_s']:.2f} CPU s), filled cache "
        f"{c['warm']['first_call_s']:.2f} s"
    )
    for key in ("batch_filter_M4", "batch_filter_M20"):
        r = results[key]["speedup_of_rplik_vs"]["statsmodels RecursiveLS.filter"]
        print(f"{key}: batch_filter is {r:.1f}x statsmodels RecursiveLS")
    s = results["swarm_60"]
    print(f"swarm of 60 over n={s['n']}: {s['seconds']}  speedup {s['speedup']:.0f}x")
    p = results["paper_preset"]
    print(
        f"paper preset 60x10x10, 3 joints, n={p['n']}: {p['seconds']:.2f} s "
        f"(paper: {p['paper_seconds']} s), {p['filters_run']} filters run"
    )
    sq = results["sqrt_rls"]
    print(f"\nsquare-root RLS, n={sq['n']}: time(other) / time(SquareRootRLS)")
    for M in (4, 20):
        for name, ratio in sq[f"M{M}"]["time_ratio_vs_sqrt"].items():
            print(f"  M={M:2d} {name:46s} {ratio:8.2f}")
    for key in ("second_generation_M4", "second_generation_M20"):
        g = results[key]
        print(f"\n{key} (issue 13 methods vs peers), n={g['n']}, M={g['M']}:")
        for v in g["vs"]:
            name = v["method"]
            print(
                f"  {name:8s} {g['rplik_samples_per_s'][name]:10.3g} samples/s  vs "
                f"{v['peer']:38s} {v['peer_samples_per_s']:10.3g}  ratio {v['ratio']:8.2f}"
            )
    print(f"\nwritten to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
