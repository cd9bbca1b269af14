"""The command line of the workbook: ``python -m workbook <command>`` (one module for all commands).

Commands
--------
figures     export every registered figure (``--out DIR --format png,pdf,svg``; ``--thumbnails DIR``)
animations  export every meshcat clip as a self-contained ``.html`` file
lp          minimum-time LP profile (Part II) to CSV for a real-time loop
book        execute every notebook and build a static HTML site
reproduce   every reproduced or added number next to the paper's (``--json FILE``, ``--compare A B``)
bench       print the performance table
course      nbgrader source notebooks of the exercises (``--build``)
hosting     the README's Binder/Colab links and the notebooks' Colab cell (``--check``: fails on a placeholder)

Every error of the package (:class:`~workbook.core.errors.WorkbookError`),
an unwritable output, Ctrl-C and a closed pipe end in a one-line message on
stderr and a non-zero exit code: 1 for errors, 2 for bad arguments (argparse),
130 for Ctrl-C.

Every output is checked before any computation (:mod:`workbook.core.files`): the folder of
``lp --out`` (the CSV and its sidecar), ``reproduce --json``, ``figures``/``animations``/``book --out``
and ``course --dir`` must exist or be creatable and be writable, and no file to be written may be a
folder, a symbolic link, a FIFO, a device, a socket or read-only. Every file is then written atomically.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from ..core.errors import ParameterError, WorkbookError

__all__ = ["build_parser", "main"]


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return v


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return v


def _names(text: str, option: str) -> list[str] | None:
    """Comma-separated names; ``None`` for an empty option, an error for one that holds only commas."""
    if not text.strip():
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ParameterError(f"{option} holds no name (got {text!r})")
    return names


def _out_dir(path: str, files=(), option: str = "--out") -> Path:
    """An output folder that exists or can be created, and the files to be written in it (checked before any work).

    Every file name is refused before the computation if it is a folder, a symbolic link, a FIFO, a device,
    a socket or read-only (:func:`workbook.core.files.check_output_paths`).
    """
    from ..core.files import check_output_dir, check_output_paths
    p = check_output_dir(path, option)
    check_output_paths([p / f for f in files], option)
    return p


def _cmd_figures(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from ..viz.figures.export import check_export, export, export_thumbnails, figure_table
    formats, keys, style, dpi = check_export(_names(args.format, "--format") or ["png"],
                                             _names(args.only, "--only"), args.style, args.dpi)
    if args.list:
        print(figure_table(fmt=formats[0]))
        return 0
    keys_all = list(keys)                        # check_export resolved None to every registered key
    if args.thumbnails:
        paths = export_thumbnails(_out_dir(args.thumbnails, [f"{k}.png" for k in keys_all], "--thumbnails"),
                                  keys=keys)
        print(f"wrote {len(paths)} thumbnails to {args.thumbnails}")
        return 0
    out = _out_dir(args.out or "figures", [f"{k}.{fmt}" for k in keys_all for fmt in formats])
    paths = export(out, formats=formats, keys=keys, style=style, dpi=dpi)
    print(f"wrote {len(paths)} files to {out}")
    return 0


def _cmd_animations(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from ..core.validate import check_names
    from ..viz.scenes.clip_registry import CLIPS, export_clips
    names = _names(args.only, "--only")
    names = list(CLIPS) if names is None else check_names(names, CLIPS, "--only")
    out = _out_dir(args.out, [f"{n}.html" for n in names])
    paths = export_clips(out, names=names)
    print(f"wrote {len(paths)} clips to {args.out}")
    return 0


def _cmd_book(args) -> int:
    from .book import _TIMES, BookBuildError, build_book, list_notebooks
    nbs = list_notebooks()
    prefixes = _names(args.only, "--only")
    if prefixes:
        nbs = [p for p in nbs if any(p.name.startswith(x) for x in prefixes)]
        if not nbs:
            raise ParameterError(f"--only matched no notebook (prefixes {prefixes})")
    out = _out_dir(args.out, ["index.html", _TIMES] + [p.stem + ".html" for p in nbs])
    try:
        pages = build_book(out, notebooks=nbs, timeout=args.timeout, workers=args.workers,
                           notebook_timeout=args.notebook_timeout)
    except BookBuildError as exc:          # every page is written, the failed ones show their error
        n_failed = sum(1 for pg in exc.pages if pg.failed)
        print(f"wrote {len(exc.pages)} pages ({n_failed} of them failed) and index.html to {args.out}")
        print(f"book: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {len(pages)} pages and index.html to {args.out}")
    return 0


def _cmd_bench(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .bench import run
    from .bench_peers import peer_rows
    run(quick=args.quick, lab=args.lab, sections=[peer_rows] if args.peers else None)
    return 0


def _cmd_course(args) -> int:
    from .course import COURSE_DIR, build_sources
    if not args.build:
        raise ParameterError("course: nothing to do; --build writes the nbgrader source notebooks")
    _out_dir(Path(args.dir or COURSE_DIR) / "source", option="--dir")
    built = build_sources(args.dir or COURSE_DIR, _names(args.only, "--only"))
    for path, ids in built["written"].items():
        print(f"{path}: exercises {', '.join(ids)}")
    for stem, problem in built["problems"].items():
        print(f"skipped {stem}: {problem}", file=sys.stderr)
    return 1 if built["problems"] else 0


def _cmd_hosting(args) -> int:
    from .hosting import apply, load_hosting, publish_problems
    root = Path(args.root)
    if not (root / "pyproject.toml").is_file() or not (root / "notebooks").is_dir():
        raise ParameterError(f"--root {args.root!r} is not the workbook's repository (no pyproject.toml, notebooks/)")
    if args.allow_placeholder and not args.check:
        raise ParameterError("--allow-placeholder only goes with --check (writing never fails on a placeholder)")
    changed = apply(root, check=args.check)
    verb = "out of step" if args.check else "updated"
    for path in changed:
        print(f"{verb}: {path.relative_to(root)}")
    host = load_hosting(root)
    if not changed:
        print(f"README links and notebook set-up cells are in step with pyproject.toml ({host.url} at {host.ref})")
    problems = publish_problems(host)
    fatal = args.check and not args.allow_placeholder
    for problem in problems:
        print(f"{'not published' if fatal else 'note'}: {problem}", file=sys.stderr if fatal else sys.stdout)
    return 1 if (args.check and changed) or (fatal and problems) else 0


def _cmd_reproduce(args) -> int:
    from .reproduce import compare, format_table, markdown_table, read_json, report, write_json
    if args.compare:
        first, second = (read_json(f) for f in args.compare)
        problems = compare(first, second)
        for line in problems:
            print(line)
        print(f"{len(first)} records compared: " + (f"{len(problems)} disagree beyond their precision"
                                                    if problems else "all agree within their precision"))
        return 1 if problems else 0
    if args.json and args.json != "-":
        from ..core.files import check_output_path
        check_output_path(args.json, "--json")            # before the computation
    only = _names(args.only, "--only")
    records = report(only=only, progress=lambda n: print(f"computing {n} ...", file=sys.stderr, flush=True))
    if args.json == "-":
        import dataclasses
        import json
        print(json.dumps([dataclasses.asdict(r) for r in records], indent=1))
    elif args.json:
        write_json(args.json, records)
        print(f"wrote {len(records)} records to {args.json}", file=sys.stderr)
    print(markdown_table(records) if args.markdown else format_table(records))
    return 0


def _cmd_lp(args) -> int:
    from ..partII import DEFAULT_SOLVERS, FAST_SOLVERS, decimate, load_two_mass, min_time, write_profile_csv
    from ..partII.lp.formulation import input_floor
    params = load_two_mass(args.params or "two_mass")
    T = args.T if args.T is not None else params.T
    from ..partII.lp.profile_csv import check_profile_output
    to_stdout = args.out == "-"
    out = Path(args.out)
    if not to_stdout:
        check_profile_output(out, "--out")        # the CSV and its sidecar, before the solve
    if args.coarse_T is not None and args.coarse_T <= T:
        raise ParameterError(f"--coarse-T must be larger than --T = {T:g} s, got {args.coarse_T:g}")
    solvers = FAST_SOLVERS if args.fast else DEFAULT_SOLVERS
    res = min_time(params, design=args.design, T=T, time_limit=args.time_limit, solvers=solvers,
                   coarse_T=args.coarse_T, time_budget=args.time_budget, braking=args.braking,
                   progress=(lambda s: print(s, file=sys.stderr)) if args.verbose else False)
    if args.decimate > res.N:
        raise ParameterError(f"--decimate must be <= N = {res.N} samples of the profile, got {args.decimate}")
    u, Th = decimate(res.u, args.decimate), args.decimate * T        # M = 1: a copy of the profile
    info = sys.stderr if to_stdout else sys.stdout
    u_bounds = (input_floor(params.Umax, args.braking), params.Umax)    # recorded in the sidecar
    if to_stdout:
        sys.stdout.write(write_profile_csv("-", u, Th, design=args.design, u_bounds=u_bounds))
    else:
        write_profile_csv(out, u, Th, design=args.design, u_bounds=u_bounds)
    bounds = ("0 <= u <= Umax (eq. (8))", "-Umax <= u <= Umax (braking)")[bool(args.braking)]
    print(f"design {args.design}, {bounds}: t_min = {res.t_min:.4f} s, N = {res.N} samples of T = {T:g} s",
          file=info)
    print(f"LP solves: {res.n_solves}, solver time {res.solve_time:.2f} s, wall {res.wall_time:.2f} s",
          file=info)
    print(f"rigid-body lower bound {res.lower_bound:.4f} s", file=info)
    if res.undecided:
        print(f"warning: undecided LPs at N = {res.undecided} (time limit or solver failure): "
              "t_min is an upper bound", file=info)
    if res.stopped_by:
        print(f"warning: search stopped early, {res.stopped_by}: t_min is an upper bound", file=info)
    print(f"wrote {len(u)} rows (each held {Th:g} s) to {'stdout' if to_stdout else out}", file=info)
    return 0


def _cmd_emulate(args) -> int:
    from ..lab.emulator import serve
    serve(args.bench, realtime=not args.lockstep, watchdog_ms=args.watchdog_ms)
    return 0


def _cmd_export_c(args) -> int:
    from ..lab.export_c import main as export_main
    return export_main(args.rest)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(prog="python -m workbook",
                                description="Workbook: motion control under friction and damping uncertainty")
    sub = p.add_subparsers(dest="command", metavar="command")
    f = sub.add_parser("figures", help="export every figure of the notebooks (png, pdf, svg)")
    f.add_argument("--out", default="", help="output folder (default figures/)")
    f.add_argument("--format", default="png", help="comma-separated: png,pdf,svg (default png)")
    f.add_argument("--only", default="", help="comma-separated figure keys (default: all)")
    f.add_argument("--style", default="notebook",
                   help="notebook (as shown), paper (3.5 in column, small fonts) or slides (16:9, large fonts)")
    f.add_argument("--dpi", type=_positive_float, default=None, help="PNG resolution (default: the style's)")
    f.add_argument("--list", action="store_true",
                   help="print the Markdown table paper figure -> file -> notebook and exit")
    f.add_argument("--thumbnails", default="", metavar="DIR",
                   help="write a 320 px PNG of each figure (the README's table: docs/img/figures) and exit")
    f.set_defaults(func=_cmd_figures)
    a = sub.add_parser("animations", help="export every meshcat clip as a self-contained .html file")
    a.add_argument("--out", required=True, help="output folder")
    a.add_argument("--only", default="", help="comma-separated clip names (default: all)")
    a.set_defaults(func=_cmd_animations)
    lp = sub.add_parser("lp", help="minimum-time LP profile (Part II) to CSV for a real-time loop")
    lp.add_argument("--design", choices=("nominal", "robust"), default="nominal",
                    help="nominal (eqs. (5)-(8)) or robust to stiffness errors (eq. (16))")
    lp.add_argument("--params", default=None, help="parameter JSON file (default: the shipped two_mass set)")
    lp.add_argument("--T", type=_positive_float, default=None, help="LP sampling time in s (default from params)")
    lp.add_argument("--decimate", type=_positive_int, default=1,
                    help="export every M-th sample, each held M*T (5 for the paper's 5 ms loop)")
    lp.add_argument("--coarse-T", type=_positive_float, default=None,
                    help="search at this coarser sampling time first (default: below --T 0.0005 a cascade of 10x coarser searches up to 0.001)")
    lp.add_argument("--time-limit", type=_positive_float, default=20.0, help="per-LP time limit in s")
    lp.add_argument("--time-budget", type=_positive_float, default=120.0,
                    help="wall-time budget of the whole search in s (default 120)")
    lp.add_argument("--fast", action="store_true",
                    help="Clarabel, then HiGHS interior point only (the default also falls back to dual simplex)")
    lp.add_argument("--braking", action="store_true",
                    help="allow negative torque, -Umax <= u <= Umax, instead of the paper's 0 <= u <= Umax")
    lp.add_argument("--verbose", action="store_true", help="print every LP solve on stderr")
    lp.add_argument("--out", required=True, help="output CSV file, or - for stdout")
    lp.set_defaults(func=_cmd_lp)
    em = sub.add_parser("emulate", help="serve a virtual bench over the serial protocol on a pseudo-terminal "
                                        "(Linux, macOS) until Ctrl-C")
    em.add_argument("--bench", choices=("two-mass", "linear-axis"), default="two-mass", help="which virtual bench")
    em.add_argument("--lockstep", action="store_true",
                    help="take sample k+1 only after the host's output for sample k (default: real time)")
    em.add_argument("--watchdog-ms", type=_positive_int, default=50, help="watchdog time in ms (default 50)")
    em.set_defaults(func=_cmd_emulate)
    ec = sub.add_parser("export-c", add_help=False,
                        help="write the LP profile, the impulse law and the pulse correction as C (--help for options)")
    ec.set_defaults(func=_cmd_export_c)         # its own options: workbook.lab.export_c parses them
    b = sub.add_parser("book", help="execute every notebook and build a static HTML site")
    b.add_argument("--out", required=True, help="output folder")
    b.add_argument("--only", default="", help="comma-separated notebook prefixes (default: all)")
    b.add_argument("--timeout", type=_positive_int, default=300, help="time limit per cell in s (default 300)")
    b.add_argument("--notebook-timeout", type=_positive_int, default=900,
                   help="time limit per notebook in s (default 900)")
    b.add_argument("--workers", type=_positive_int, default=2, help="notebooks executed at once (default 2)")
    b.set_defaults(func=_cmd_book)
    r = sub.add_parser("reproduce", help="every reproduced or added number next to the paper's")
    r.add_argument("--json", default="", help="also write the records as JSON to this file (- for stdout)")
    r.add_argument("--markdown", action="store_true", help="print the Markdown table the README embeds")
    r.add_argument("--only", default="", help="comma-separated report sections (default: all)")
    r.add_argument("--compare", nargs=2, metavar=("A.json", "B.json"),
                   help="compare two reports written by --json key by key within each key's precision "
                        "(exit 1 if they disagree); computes nothing")
    r.set_defaults(func=_cmd_reproduce)
    be = sub.add_parser("bench", help="print the performance table against its goals")
    be.add_argument("--quick", action="store_true", help="fewer repetitions")
    be.add_argument("--peers", action="store_true",
                    help="only the comparison with what a user would write instead (solve_ivp, linprog, cold processes)")
    be.add_argument("--lab", action="store_true",
                    help="only the bench: real-time loop timing at 200 Hz and 1 kHz, the exported C per call")
    be.set_defaults(func=_cmd_bench)
    c = sub.add_parser("course", help="the nbgrader course kit: --build writes course/source/<assignment>/")
    c.add_argument("--build", action="store_true", help="write the nbgrader source notebooks")
    c.add_argument("--dir", default="", help="course root (default: the repository's course/)")
    c.add_argument("--only", default="", help="comma-separated notebook stems (default: all with exercises)")
    c.set_defaults(func=_cmd_course)
    h = sub.add_parser("hosting", help="write the README's Binder/Colab links and the notebooks' Colab cell")
    h.add_argument("--root", default=".", help="the repository folder (default: the current folder)")
    h.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if anything is out of step or the address is a placeholder")
    h.add_argument("--allow-placeholder", action="store_true",
                   help="with --check: report a placeholder address as a note, not a failure (before publishing)")
    h.set_defaults(func=_cmd_hosting)
    return p


def main(argv=None) -> int:
    """Run one command.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit code: 0 success (or no command: the help is printed), 1 error,
        130 interrupted.

    Raises
    ------
    SystemExit
        From argparse: code 2 for bad arguments, 0 after ``--help``.
    """
    parser = build_parser()
    args, rest = parser.parse_known_args(argv)
    if getattr(args, "command", None) == "export-c":
        args.rest = rest
    elif rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except WorkbookError as exc:
        print(f"error: {exc}", file=sys.stderr)
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):      # e.g. `python -m workbook lp --out - | head`
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())  # no second error when Python flushes stdout at exit
            return 1
        print(f"error: {exc.strerror or exc}{f': {exc.filename}' if exc.filename else ''}", file=sys.stderr)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 1
