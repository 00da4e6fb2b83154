"""The DaISy flexible robot arm (96-009) modelled by every polynomial family, beside SARIMAX.

Reaction torque ``u`` in, arm acceleration ``y`` out, 1,024 samples (sample time not given by
DaISy). The first 700 samples choose the orders and estimate the models; the last 324 only
validate them:

1. orders: each family's grid is fitted on samples 0-499 and scored by the simulation fit
   (NRMSE, %) on samples 500-699 (:func:`rplik.polynomial.select_orders`); the delay ``nk``
   is chosen once, on ARX, and kept for the other families;
2. the chosen orders are estimated on samples 0-699: batch (least squares for ARX,
   prediction error for the others); recursive from a cold start (the defaults: ``"rls"``,
   ``P0 = 1000``, ``θ = 0``, one pass over samples 0-699); and recursive from a warm start
   (``x0`` the batch estimate of samples 0-349, ``P0 = 1e-3``, the registers primed by running
   samples 0-349 with adaptation off, then one pass over 350-699: how a recursive model is
   deployed on a plant identified offline);
3. each model runs over the whole record and is scored on samples 700-1023: one-step
   prediction and simulation fit;
4. ARMAX is also estimated by statsmodels' SARIMAX (exact maximum likelihood, the lagged
   ``y`` and ``u`` as regressors and an MA(nc) error: the same model class), on the same
   samples, and scored the same way.

Run: ``python docs/scripts/daisy_arm.py [--record FILE] [--json FILE]``. ``--record`` is the
``robot_arm.dat`` that ``rplik datasets fetch daisy_robot_arm`` prints; without it the script
reads the shared development copy, ``$RPLIK_SHARED/realdata/daisy_robot_arm/robot_arm.dat``
(default ``../shared`` beside the checkout), as the tests do. ``tests/polynomial/test_daisy.py`` runs :func:`study` and checks its figures;
``docs/polynomial-models.md`` quotes its table.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from rplik.datasets import read_daisy
from rplik.exceptions import StabilityWarning
from rplik.polynomial import (
    PolynomialModel,
    PolynomialOrders,
    RecursiveARMAX,
    RecursiveARX,
    RecursiveBJ,
    RecursiveOE,
    estimate,
    order_grid,
    select_orders,
)

__all__ = ["study", "table"]
from rplik.polynomial.regressors import lagged_regressor

N_SELECT, N_FIRST = 500, 700
RECORD = Path("realdata") / "daisy_robot_arm" / "robot_arm.dat"
N_WARM = 350


def default_path() -> Path:
    """Where the record is: ``$RPLIK_SHARED`` or ``../shared`` beside the checkout."""
    shared = os.environ.get("RPLIK_SHARED", Path(__file__).resolve().parents[2].parent / "shared")
    return Path(shared) / RECORD


def grids(nk: int) -> dict[str, list[dict[str, int]]]:
    """The candidate orders of ARMAX, OE and BJ (ARX's are in :func:`study`)."""
    same = [{"na": n, "nb": n} for n in (4, 6, 8)]
    return {
        "armax": [{**g, "nc": nc, "nk": nk} for g in same for nc in (1, 2)],
        "oe": order_grid("oe", nb=[4, 6, 8], nf=[4, 6, 8], nk=nk),
        "bj": [
            {"nb": n, "nf": n, "nc": nc, "nd": nd, "nk": nk}
            for n in (4, 6)
            for nc in (1, 2)
            for nd in (1, 2)
        ],
    }


RECURSIVE = {"arx": RecursiveARX, "armax": RecursiveARMAX, "oe": RecursiveOE, "bj": RecursiveBJ}


def _scores(model: PolynomialModel, y: np.ndarray, u: np.ndarray) -> dict[str, float]:
    return {
        "fit_prediction": model.fit(y, u, kind="prediction", start=N_FIRST),
        "fit_simulation": model.fit(y, u, kind="simulation", start=N_FIRST),
    }


def sarimax_armax(y: np.ndarray, u: np.ndarray, orders: dict[str, int]) -> PolynomialModel:
    """ARMAX by statsmodels' SARIMAX on samples 0..N_FIRST-1, as a PolynomialModel."""
    from statsmodels.tsa.statespace.sarimax import SARIMAX

    arx_part = PolynomialOrders("arx", na=orders["na"], nb=orders["nb"], nk=orders["nk"])
    lag = PolynomialOrders("armax", **orders).max_lag
    X = lagged_regressor(arx_part, y[:N_FIRST], u[:N_FIRST])[lag:]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # statsmodels' convergence chatter
        res = SARIMAX(y[lag:N_FIRST], exog=X, order=(0, 0, orders["nc"]), trend="n").fit(
            disp=False, maxiter=500
        )
    d = arx_part.n_params + orders["nc"]
    return PolynomialModel(
        PolynomialOrders("armax", **orders),
        np.asarray(res.params[:d]),
        noise_variance=float(res.params[d]),
        method="SARIMAX (exact ML)",
        meta={"converged": bool(res.mle_retvals.get("converged", True))},
    )


def study(path: str | Path | None = None, *, with_sarimax: bool = True) -> dict[str, Any]:
    """Run the study of the module's docstring; returns the chosen orders and the fit table."""
    rec = read_daisy(path or default_path(), names=("u", "y"))
    u, y = rec["u"], rec["y"]
    first = slice(0, N_FIRST)
    out: dict[str, Any] = {"n_samples": int(y.size), "rows": [], "orders": {}}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        arx_grid = order_grid("arx", na=list(range(2, 11)), nb=list(range(2, 11)), nk=[0, 1])
        arx_grid = [g for g in arx_grid if g["na"] == g["nb"]]
        sel = select_orders(y[first], u[first], family="arx", grid=arx_grid, n_estimation=N_SELECT)
        chosen = {"arx": sel.best}
        nk = sel.best["nk"]
        for family, grid in grids(nk).items():
            sel = select_orders(y[first], u[first], family=family, grid=grid, n_estimation=N_SELECT)
            chosen[family] = sel.best
        out["orders"] = chosen
        for family, orders in chosen.items():
            batch = estimate(family, y[first], u[first], **orders)
            cold = RECURSIVE[family](**orders)
            cold.batch_filter(y[first], u[first])
            start = estimate(family, y[:N_WARM], u[:N_WARM], **orders)
            warm = RECURSIVE[family](**orders, x0=start.parameters, P0=1e-3)
            warm.enable_adaptation = False  # the registers follow samples 0-349, θ stays
            warm.batch_filter(y[:N_WARM], u[:N_WARM])
            warm.enable_adaptation = True
            warm.batch_filter(y[N_WARM:N_FIRST], u[N_WARM:N_FIRST])
            runs = (("batch", batch.method, batch, 0),
                    ("cold", "recursive, cold start", cold.to_model(), cold.n_projections_),
                    ("warm", "recursive, warm start", warm.to_model(), warm.n_projections_))  # fmt: skip
            for _, label, model, projections in runs:
                radius = model.denominator_radius()
                out["rows"].append({
                    "family": family.upper(),
                    "orders": PolynomialOrders(family, **orders).describe(),
                    "method": label, **_scores(model, y, u),
                    "stable": all(radius.get(p, 0.0) < 1.0 for p in ("A", "F")),
                    "projections": projections,
                })  # fmt: skip
            if family == "armax":
                out["armax_batch"] = {"parameters": batch.parameters.tolist(),
                                      "std": batch.std.tolist()}  # fmt: skip
    if with_sarimax:
        sm = sarimax_armax(y, u, chosen["armax"])
        out["rows"].append({
            "family": "ARMAX", "orders": sm.orders.describe(), "method": sm.method,
            **_scores(sm, y, u), "stable": sm.denominator_radius()["A"] < 1.0, "projections": 0,
        })  # fmt: skip
        out["armax_sarimax"] = {
            "parameters": sm.parameters.tolist(),
            "converged": sm.meta["converged"],
        }
    out["seconds"] = time.perf_counter() - t0
    return out


def table(result: dict[str, Any]) -> str:
    """The fit table as Markdown."""
    lines = [
        "| family | orders | method | one-step fit (%) | simulation fit (%) | projections |",
        "|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        sim = f"{r['fit_simulation']:.1f}" if r["stable"] else "diverges (unstable A F)"
        lines.append(
            f"| {r['family']} | {r['orders']} | {r['method']} | {r['fit_prediction']:.1f} | {sim} "
            f"| {r['projections']} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--record",
        type=Path,
        help="robot_arm.dat, e.g. as 'rplik datasets fetch daisy_robot_arm' prints it "
        "(default: the shared development copy)",
    )
    parser.add_argument("--json", type=Path, help="also write the result as JSON")
    parser.add_argument("--no-sarimax", action="store_true", help="skip statsmodels' SARIMAX")
    args = parser.parse_args()
    result = study(args.record, with_sarimax=not args.no_sarimax)
    print(table(result))
    if "armax_sarimax" in result:
        b, s = (
            np.array(result["armax_batch"]["parameters"]),
            np.array(result["armax_sarimax"]["parameters"]),
        )
        z = (s - b) / np.array(result["armax_batch"]["std"])
        print(f"\nARMAX, rplik (prediction error) vs SARIMAX (exact ML): largest |difference| "
              f"{np.abs(s - b).max():.3g} = {np.abs(z).max():.2f} sigma of rplik's estimate")  # fmt: skip
    print(f"({result['seconds']:.1f} s)")
    if args.json:
        from rplik._atomic import atomic_write

        atomic_write(args.json, json.dumps(result, indent=2) + "\n", overwrite=True)


if __name__ == "__main__":
    main()
