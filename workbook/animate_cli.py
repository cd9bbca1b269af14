"""Sub-commands ``animations`` and ``book`` of ``python -m workbook``.

``animations --out DIR [--only a,b]``
    write every meshcat clip as a self-contained ``DIR/<name>.html``
    (:func:`workbook.animate.export_clips`).
``book --out DIR [--only 00,12]``
    execute the notebooks and build the static HTML site
    (:func:`workbook.book.build_book`); ``--only`` keeps the notebooks whose
    file names start with one of the given prefixes (default: all).
"""
from __future__ import annotations

__all__ = ["add_parser"]


def _cmd_animations(args) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from .animate import export_clips
    names = [n.strip() for n in args.only.split(",") if n.strip()] or None
    paths = export_clips(args.out, names=names)
    print(f"wrote {len(paths)} clips to {args.out}")
    return 0


def _cmd_book(args) -> int:
    from .book import build_book, list_notebooks
    nbs = list_notebooks()
    prefixes = [p.strip() for p in args.only.split(",") if p.strip()]
    if prefixes:
        nbs = [p for p in nbs if any(p.name.startswith(x) for x in prefixes)]
        if not nbs:
            raise ValueError(f"--only matched no notebook (prefixes {prefixes})")
    pages = build_book(args.out, notebooks=nbs, timeout=args.timeout)
    print(f"wrote {len(pages)} pages and index.html to {args.out}")
    return 0


def add_parser(sub) -> None:
    """Add the ``animations`` and ``book`` sub-commands to argparse subparsers ``sub``."""
    a = sub.add_parser("animations", help="export every meshcat clip as a static .html file")
    a.add_argument("--out", required=True, help="output directory")
    a.add_argument("--only", default="", help="comma-separated clip names (default: all)")
    a.set_defaults(func=_cmd_animations)
    b = sub.add_parser("book", help="execute all notebooks and build a static HTML site")
    b.add_argument("--out", required=True, help="output directory")
    b.add_argument("--only", default="", help="comma-separated notebook prefixes (default: all)")
    b.add_argument("--timeout", type=int, default=300, help="time limit per cell in s (default 300)")
    b.set_defaults(func=_cmd_book)
