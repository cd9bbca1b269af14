"""Command line of the workbook: ``python -m workbook <command>``.

Commands
--------
figures     export every registered figure (``--out DIR --format png,pdf,svg``)
bench       print the performance figures
"""
from __future__ import annotations

import argparse
import sys

import matplotlib


def _cmd_figures(args) -> int:
    matplotlib.use("Agg")
    from .figures import export
    formats = [f.strip() for f in args.format.split(",") if f.strip()]
    keys = args.only.split(",") if args.only else None
    paths = export(args.out, formats=formats, keys=keys)
    print(f"wrote {len(paths)} files to {args.out}")
    return 0


def _cmd_bench(args) -> int:
    matplotlib.use("Agg")
    from .bench import run
    run(quick=args.quick)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command."""
    p = argparse.ArgumentParser(prog="python -m workbook",
                                description="Workbook: motion control under friction and damping uncertainty")
    sub = p.add_subparsers(dest="command", metavar="command")
    f = sub.add_parser("figures", help="export every figure (one file per paper figure)")
    f.add_argument("--out", required=True, help="output directory")
    f.add_argument("--format", default="png", help="comma-separated: png,pdf,svg (default png)")
    f.add_argument("--only", default="", help="comma-separated figure keys (default: all)")
    f.set_defaults(func=_cmd_figures)
    b = sub.add_parser("bench", help="print performance figures")
    b.add_argument("--quick", action="store_true", help="fewer repetitions")
    b.set_defaults(func=_cmd_bench)
    from . import animate_cli, lp_cli
    lp_cli.add_parser(sub)
    animate_cli.add_parser(sub)
    return p


def main(argv=None) -> int:
    """Entry point; returns the exit code (2 for bad arguments, 1 for bad values)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
