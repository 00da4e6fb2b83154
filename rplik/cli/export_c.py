"""``rplik export-c``: the recursive estimator as dependency-free C99 for a controller."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from rplik.cli._types import HelpFormatter, positive_float

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``export-c`` subcommand."""
    parser = subparsers.add_parser(
        "export-c",
        help="write the RLS or recursive ARX estimator as dependency-free C99",
        description=(
            "Write a C99 header and source (fixed sizes, no allocation, no library calls) of "
            "recursive least squares with forgetting and anti-windup, on given regressors "
            "(--method rls) or inside a recursive ARX model (--method arx), and a small "
            "example main.c. Built without floating-point contraction (cc -std=c99 -O2 "
            "-ffp-contract=off) it computes what rplik.filters.RecursiveLeastSquares and "
            "rplik.polynomial.RecursiveARX compute, to the last bits."
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "--method", choices=("rls", "arx"), required=True, help="plain RLS or recursive ARX"
    )
    parser.add_argument(
        "--dim",
        required=True,
        metavar="M | NA,NB[,NK]",
        help="rls: the number of parameters M; arx: the orders na,nb[,nk] (MATLAB's "
        "[na nb nk]; nk, the input delay in samples, default 1)",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--lam", type=positive_float, default=1.0, help="forgetting factor in (0, 1]"
    )
    parser.add_argument("--p0", type=positive_float, default=1000.0, help="initial covariance P0 I")
    parser.add_argument(
        "--max-trace",
        type=positive_float,
        default=None,
        help="anti-windup bound on trace(P) (default: off)",
    )
    parser.add_argument(
        "--prefix",
        default=None,
        help="C identifier prefix and file name (default: rplik_rls or rplik_arx)",
    )
    parser.add_argument(
        "--force", action="store_true", help="overwrite existing files (default: refuse)"
    )
    parser.set_defaults(func=run)


def _dims(method: str, text: str) -> dict[str, int]:
    """``--dim`` as export_c's keyword arguments (a malformed value: ParameterError, exit 2)."""
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        values = []
    if method == "rls" and len(values) == 1:
        return {"dim": values[0]}
    if method == "arx" and len(values) in (2, 3):
        return dict(zip(("na", "nb", "nk"), values, strict=False))
    from rplik.exceptions import ParameterError

    expected = "one integer M" if method == "rls" else "na,nb or na,nb,nk (integers)"
    raise ParameterError(f"--dim for --method {method} must be {expected}. Got {text!r} instead.")


def run(args: argparse.Namespace) -> int:
    """Write the files; print what was written."""
    from rplik.polynomial.codegen import export_c

    words = ["--method", args.method, "--dim", args.dim, "--lam", repr(args.lam)]
    words += ["--p0", repr(args.p0)]
    if args.max_trace is not None:
        words += ["--max-trace", repr(args.max_trace)]
    if args.prefix is not None:
        words += ["--prefix", args.prefix]
    command = "rplik export-c " + shlex.join([*words, "--out", str(args.out)])
    paths = export_c(
        args.method,
        args.out,
        lam=args.lam,
        P0=args.p0,
        max_trace=args.max_trace,
        prefix=args.prefix,
        overwrite=args.force,
        command=command,
        overwrite_flag="--force",
        **_dims(args.method, args.dim),
    )
    for path in paths:
        print(path)
    main = paths[-1].parent
    print(
        f"build: cd {main} && cc -std=c99 -O2 -ffp-contract=off -o example main.c {paths[1].name}"
    )
    return 0
