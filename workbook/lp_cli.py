"""``python -m workbook lp``: minimum-time LP profile to CSV for a real-time controller.

Example::

    python -m workbook lp --design robust --decimate 5 --out profile.csv

writes ``t_s,u_Nm`` (one row per held input sample, ``t_s`` its start time;
with ``--decimate M`` each row is held ``M*T``) and prints t_min, N, the number
of LP solves and the solver time.
"""
from __future__ import annotations

import sys
from pathlib import Path


def _positive_float(text: str) -> float:
    import argparse
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return v


def _positive_int(text: str) -> int:
    import argparse
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return v


def _cmd_lp(args) -> int:
    from .lp import DEFAULT_SOLVERS, FAST_SOLVERS, decimate, min_time, write_profile_csv
    from .stickslip import load_two_mass
    params = load_two_mass(args.params)
    T = args.T if args.T is not None else params.T
    out = Path(args.out)
    if out.exists() and out.is_dir():
        raise ValueError(f"--out {args.out!r} is a directory; give a file name")
    if not out.parent.exists():
        raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    solvers = FAST_SOLVERS if args.fast else DEFAULT_SOLVERS
    if args.coarse_T is not None and args.coarse_T <= T:
        raise ValueError(f"--coarse-T must be larger than --T = {T:g} s, got {args.coarse_T:g}")
    res = min_time(params, design=args.design, T=T, time_limit=args.time_limit, solvers=solvers,
                   coarse_T=args.coarse_T,
                   progress=(lambda s: print(s, file=sys.stderr)) if args.verbose else False)
    u, Th = res.u, T
    if args.decimate > 1:
        u, Th = decimate(res.u, args.decimate), args.decimate * T
    write_profile_csv(out, u, Th)
    print(f"design {args.design}: t_min = {res.t_min:.4f} s, N = {res.N} samples of T = {T:g} s")
    print(f"LP solves: {res.n_solves}, solver time {res.solve_time:.2f} s, wall {res.wall_time:.2f} s")
    print(f"rigid-body lower bound {res.lower_bound:.4f} s")
    if res.undecided:
        print(f"warning: undecided LPs at N = {res.undecided} (time limit or solver failure): "
              "t_min is an upper bound")
    print(f"wrote {len(u)} rows (each held {Th:g} s) to {out}")
    return 0


def add_parser(sub) -> None:
    """Add the ``lp`` sub-command to the argparse sub-parsers ``sub``."""
    p = sub.add_parser("lp", help="minimum-time LP profile (Part II) to CSV")
    p.add_argument("--design", choices=("nominal", "robust"), default="nominal",
                   help="nominal (eqs. (5)-(8)) or robust to stiffness errors (eq. (16))")
    p.add_argument("--params", default=None, help="parameter JSON file (default data/two_mass.json)")
    p.add_argument("--T", type=_positive_float, default=None, help="LP sampling time in s (default from params)")
    p.add_argument("--decimate", type=_positive_int, default=1,
                   help="export every M-th sample, each held M*T (5 for the paper's 5 ms loop)")
    p.add_argument("--coarse-T", type=_positive_float, default=None,
                   help="search at this coarser sampling time first (e.g. 0.001 for --T 0.0001): "
                        "about two LPs at the fine T")
    p.add_argument("--time-limit", type=_positive_float, default=20.0, help="per-LP time limit in s")
    p.add_argument("--fast", action="store_true", help="Clarabel first (faster), HiGHS interior point as fallback")
    p.add_argument("--verbose", action="store_true", help="print every LP solve on stderr")
    p.add_argument("--out", required=True, help="output CSV file")
    p.set_defaults(func=_cmd_lp)
