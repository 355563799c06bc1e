"""The README's figures and the numbers they are drawn from, kept current.

The quick campaign (campaigns/quick.toml) is deterministic: the same code gives
the same bits on any number of ranks. This module draws the README's Δz and
flow figures from a quick archive and writes the aggregates they show to
docs/figures/quick_aggregates.json; with --check it compares a fresh archive's
aggregates with that file, so a test fails when the code changes the physics
and the figures were not redrawn.

    mpirun -n 3 build/src/app/vibrobed sweep campaigns/quick.toml --out quick.h5
    python3 -m vibrobed.studies.readme_figures quick.h5 --figures docs/figures          # redraw
    python3 -m vibrobed.studies.readme_figures quick.h5 --figures docs/figures --check  # compare
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import h5py

NUMBERS = "quick_aggregates.json"
COLUMNS = ("delta_z_mean", "delta_z_sem", "I_mean", "I_sem", "done", "failed", "flags")


def aggregates(archive: Path) -> dict:
    """The grid points of the archive with the aggregates the figures show."""
    with h5py.File(archive, "r") as f:
        axes = [k for k in f.attrs["axes"].decode().split("\n") if k] if isinstance(f.attrs["axes"], bytes) \
            else [k for k in str(f.attrs["axes"]).split("\n") if k]
        params = f["grid/params"][()]
        points = []
        for g in range(params.shape[0]):
            point = {"params": {k: float(params[g][i]) for i, k in enumerate(axes)}}
            for c in COLUMNS:
                v = f[f"aggregates/{c}"][g]
                point[c] = None if isinstance(v.item(), float) and not math.isfinite(v.item()) else v.item()
            points.append(point)
    return {"campaign": "campaigns/quick.toml", "axes": axes, "points": points}


def differences(got: dict, want: dict) -> list[str]:
    if got["axes"] != want["axes"] or len(got["points"]) != len(want["points"]):
        return [f"grid differs: {got['axes']} x {len(got['points'])} against {want['axes']} x {len(want['points'])}"]
    out = []
    for a, b in zip(got["points"], want["points"]):
        for key in ("params",) + COLUMNS:
            if a[key] != b[key]:
                out.append(f"{a['params']}: {key} is {a[key]}, the figures show {b[key]}")
    return out


def redraw(archive: Path, figures: Path) -> None:
    from vibrobed.figures import delta_z, flow

    delta_z.main([str(archive), "--out", str(figures / "quick_delta_z.png")])
    flow.main([str(archive), "--out", str(figures / "quick_flow")])
    for extra in figures.glob("quick_flow_dc*.png"):
        if extra.name != "quick_flow_dc30.png":  # the README shows the wide tube only
            extra.unlink()
    (figures / NUMBERS).write_text(json.dumps(aggregates(archive), indent=1) + "\n")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.readme_figures", description=__doc__.split("\n\n")[0])
    p.add_argument("archive", type=Path, help="an archive of campaigns/quick.toml")
    p.add_argument("--figures", type=Path, required=True, help="the figure directory (docs/figures)")
    p.add_argument("--check", action="store_true", help="compare only: exit 1 if the figures are stale")
    args = p.parse_args(argv)
    if not args.check:
        redraw(args.archive, args.figures)
        print(f"redrew the README figures and {args.figures / NUMBERS}")
        return 0
    want = json.loads((args.figures / NUMBERS).read_text())
    diff = differences(aggregates(args.archive), want)
    if diff:
        print("the README figures are stale (the quick campaign's results changed): redraw them with\n"
              "  python3 -m vibrobed.studies.readme_figures ARCHIVE --figures docs/figures", file=sys.stderr)
        for line in diff[:20]:
            print("  " + line, file=sys.stderr)
        return 1
    print(f"the README figures match a fresh quick campaign ({len(want['points'])} grid points)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
