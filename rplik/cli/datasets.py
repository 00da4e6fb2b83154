"""``rplik datasets``: the public real-robot logs rplik knows (``list``) and gets (``fetch``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rplik.cli._types import HelpFormatter

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``datasets`` subcommand with its ``list`` and ``fetch`` actions."""
    parser = subparsers.add_parser(
        "datasets",
        help="list or fetch the public real-robot logs the docs use",
        description=(
            "The public real-robot logs the docs and tutorials use: 'list' shows each name "
            "with its licence; 'fetch NAME' downloads its files from the original repository "
            "at a pinned commit, checks each against its SHA-256, caches them and converts "
            "the logs to rplik's schema; it prints where the files are, the licence and the "
            "citation. The cache is $RPLIK_DATA_DIR (default: the per-user cache folder), the "
            "server $RPLIK_DATA_URL (default: https://raw.githubusercontent.com); 'rplik "
            "datasets fetch --help' shows the options that override them."
        ),
        formatter_class=HelpFormatter,
    )
    actions = parser.add_subparsers(
        dest="action", required=True, metavar="ACTION", help="list or fetch"
    )
    lister = actions.add_parser(
        "list", help="the fetchable names, with licence", formatter_class=HelpFormatter
    )
    lister.set_defaults(func=run_list)
    fetcher = actions.add_parser(
        "fetch",
        help="download, verify, cache and convert one dataset",
        formatter_class=HelpFormatter,
    )
    fetcher.add_argument("name", metavar="NAME", help="a name 'rplik datasets list' shows")
    fetcher.add_argument(
        "--data-dir",
        type=Path,
        metavar="DIR",
        help="cache folder (default: $RPLIK_DATA_DIR, else the per-user cache folder)",
    )
    fetcher.add_argument(
        "--url",
        metavar="URL",
        help="server or mirror laid out as {URL}/{owner}/{repo}/{commit}/{path} (default: "
        "$RPLIK_DATA_URL, else https://raw.githubusercontent.com)",
    )
    fetcher.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="also copy the rplik-schema logs into this folder (default: leave them in the cache)",
    )
    fetcher.add_argument(
        "--force", action="store_true", help="overwrite existing files in --out (default: refuse)"
    )
    fetcher.set_defaults(func=run_fetch)


def run_list(args: argparse.Namespace) -> int:
    """Print one line per fetchable dataset: name, licence, title."""
    from rplik.datasets.download import list_remote_datasets

    items = list_remote_datasets()
    width = max(len(n) for n in items)
    for name, ds in sorted(items.items()):
        print(f"{name:<{width}}  {ds.licence:<12}  {ds.title}")
    return 0


def _progress(name: str, url: str) -> None:
    """One line on stderr per file downloaded (files found in the cache print nothing)."""
    print(f"downloading {name} from {url}", file=sys.stderr, flush=True)


def run_fetch(args: argparse.Namespace) -> int:
    """Fetch one dataset; print its files, licence and citation; copy its logs to ``--out``."""
    from rplik._atomic import atomic_write, check_output_dir, output_set
    from rplik.datasets.download import fetch

    if args.out:
        from rplik.datasets.download import list_remote_datasets

        if args.name in list_remote_datasets():  # unknown names get fetch's message below
            check_output_dir(args.out, overwrite=args.force, flag="--force")
    ds = fetch(args.name, data_dir=args.data_dir, base_url=args.url, progress=_progress)
    src = ds.source
    print(f"{ds.name}: {src.title}" if src else ds.name)
    if src:
        print(f"source:   {src.url}")
    print(f"licence:  {ds.licence}")
    print(f"citation: {ds.citation}")
    print(f"cache:    {ds.folder}")
    for title, paths in (("files", ds.files), ("tables", ds.tables), ("logs", ds.logs)):
        if paths:
            print(f"{title}:")
            for p in paths.values():
                print(f"  {p}")
    if args.out and ds.logs:
        check_output_dir(args.out, tuple(ds.logs), overwrite=args.force, flag="--force")
        with output_set(args.out):
            for name, path in ds.logs.items():
                atomic_write(args.out / name, path.read_bytes(), overwrite=args.force)
        print(f"\nWrote {', '.join(ds.logs)} to {args.out}")
    return 0
