"""The command lines: `vibrobed-report ARCHIVE` and `vibrobed-plot KIND ARCHIVE`
(console scripts of the package; `python3 -m vibrobed report|plot ...` is the
same without installing). Errors are one line on stderr: exit 2 for bad input
(a missing or foreign file, a bad option), 1 when an output cannot be written.
"""

from __future__ import annotations

import sys

PROG = "vibrobed"  # set by each entry point, for the error lines


def fail(message: str, code: int = 2):
    """Print a one-line error and exit (2: missing or bad input)."""
    print(f"{PROG}: error: {' '.join(str(message).split())}", file=sys.stderr)
    sys.exit(code)


def open_or_exit(path: str):
    from .archive import Archive, ArchiveError

    try:
        return Archive(path)
    except ArchiveError as e:
        fail(str(e))


PLOT_KINDS = {
    # kind: (module under vibrobed.figures, aliases)
    "delta-z": ("delta_z", ("delta_z", "dz")),
    "flow": ("flow", ()),
    "series": ("series", ()),
    "snapshot": ("snapshot", ()),
}


def report_main(argv=None) -> int:
    """Console script vibrobed-report."""
    global PROG
    PROG = "vibrobed-report"
    from . import report

    return report.main(argv, prog=PROG)


def plot_main(argv=None) -> int:
    """Console script vibrobed-plot: vibrobed-plot KIND ARCHIVE [options]."""
    import importlib

    global PROG
    PROG = "vibrobed-plot"
    argv = list(sys.argv[1:] if argv is None else argv)
    kinds = {k: k for k in PLOT_KINDS}
    for kind, (_, aliases) in PLOT_KINDS.items():
        kinds.update({alias: kind for alias in aliases})
    usage = f"usage: {PROG} {{{','.join(PLOT_KINDS)}}} ARCHIVE [options] (--help after the kind for its options)"
    if argv and argv[0] == "--version":
        from . import __version__

        print(f"{PROG} {__version__}")
        return 0
    if not argv or argv[0] in ("-h", "--help"):
        stream = sys.stdout if argv else sys.stderr
        print(usage, file=stream)
        print("kinds: delta-z (Δz against an axis, a panel per another), flow (flow field and I), "
              "series (surface levels at every strobe), snapshot (one frame of one case)", file=stream)
        return 0 if argv else 2
    if argv[0] not in kinds:
        print(usage, file=sys.stderr)
        fail(f"unknown plot kind '{argv[0]}' (choose from {', '.join(PLOT_KINDS)})")
    kind = kinds[argv[0]]
    module = importlib.import_module(f".figures.{PLOT_KINDS[kind][0]}", __package__)
    return module.main(argv[1:], prog=f"{PROG} {kind}")


def main(argv=None) -> int:
    """python3 -m vibrobed report|plot ..."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "report":
        return report_main(argv[1:])
    if argv and argv[0] == "plot":
        return plot_main(argv[1:])
    print("usage: python3 -m vibrobed {report,plot} ... (the console scripts vibrobed-report, vibrobed-plot)",
          file=sys.stderr)
    return 2
