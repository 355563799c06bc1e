"""docs/FINDINGS.md from an archive of campaigns/conjecture.toml: the paper's closing conjecture, tested.

Per grid point (Dc, omega, rough or smooth tube) the mean over done replicas
of each case's window mean, with the sem over replicas, of: delta z, the
packing fraction, granular temperature and pressure inside and outside the
tube, the vertical force on the tube's inner faces and the upward flux
through its mouth. Figures go next to the markdown file.

    python3 -m vibrobed.studies.findings conjecture.h5 [--out docs/FINDINGS.md]

The verdicts compare with a two-sided z test at 2 sem (combined); a
difference inside that band is written "inconclusive".
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from vibrobed.archive import open_archive

COLUMNS = ("delta_z_mean", "packing_fraction_inside", "packing_fraction_outside", "granular_temperature_inside",
           "granular_temperature_outside", "pressure_inside", "pressure_outside", "tube_force_z_inner",
           "mouth_flux_up")
WALLS = {0: "rough (discs)", 1: "smooth (flat)"}


def table(path: Path) -> tuple[list[dict], dict]:
    """One row per grid point: its axis values and (mean, sem, n) per column; and the study's cost."""
    rows = []
    with open_archive(str(path)) as a:
        wall = a.case("wall_s")
        cost = {"cases": int(a.n_done), "case_hours": float(np.nansum(wall)) / 3600.0}
        values = {c: np.asarray(a.case(c), dtype=float) for c in COLUMNS}
        for g in range(a.grid_points):
            cases = a.cases_of(g)
            row = {"point": a.grid_dict(g), "label": a.grid_label(g)}
            for c in COLUMNS:
                v = values[c][cases]
                v = v[np.isfinite(v)]
                sem = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan
                row[c] = (float(np.mean(v)) if len(v) else math.nan, sem, len(v))
            rows.append(row)
    return rows, cost


def compare(a: tuple, b: tuple) -> tuple[float, float, str]:
    """a - b with its combined sem and the verdict at 2 sem."""
    diff = a[0] - b[0]
    sem = math.hypot(a[1], b[1])
    if not (math.isfinite(diff) and math.isfinite(sem)) or sem == 0:
        return diff, sem, "inconclusive"
    if abs(diff) < 2 * sem:
        return diff, sem, "inconclusive"
    return diff, sem, "higher" if diff > 0 else "lower"


def pm(v: tuple) -> str:
    return "—" if not math.isfinite(v[0]) else (f"{v[0]:.4g} ± {v[1]:.2g}" if math.isfinite(v[1]) else f"{v[0]:.4g}")


def _err(v: float) -> float:
    """An error bar matplotlib can draw: a missing sem (one replica) draws none."""
    return v if math.isfinite(v) else 0.0


def figures(rows: list[dict], out_dir: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []

    def series(key, walls=None):
        pts = [r for r in rows if walls is None or r["point"].get("tube.walls", 0) == walls]
        pts.sort(key=lambda r: (r["point"].get("drive.omega", 0), r["point"].get("tube.dc", 0)))
        return pts

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, q in zip(axes, ("packing_fraction", "granular_temperature", "pressure")):
        for side, marker in (("inside", "o"), ("outside", "s")):
            pts = series(q, 0)
            x = [r["point"].get("tube.dc", math.nan) + 0.3 * (side == "outside") for r in pts]
            ax.errorbar(x, [r[f"{q}_{side}"][0] for r in pts], yerr=[_err(r[f"{q}_{side}"][1]) for r in pts],
                        fmt=marker, label=side)
        ax.set_xlabel("Dc")
        ax.set_title(q.replace("_", " ") + " (rough tube)")
        ax.legend()
    fig.tight_layout()
    names.append("findings_inside_outside.png")
    fig.savefig(out_dir / names[-1], dpi=90)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for walls, marker in ((0, "o"), (1, "s")):
        pts = series("", walls)
        dc = [r["point"].get("tube.dc", math.nan) for r in pts]
        for ax, key in zip(axes, ("tube_force_z_inner", "delta_z_mean")):
            ax.errorbar(dc, [r[key][0] for r in pts], yerr=[_err(r[key][1]) for r in pts], fmt=marker, label=WALLS[walls])
            ax.set_xlabel("Dc")
            ax.set_title(key.replace("_", " "))
        axes[2].errorbar([r["mouth_flux_up"][0] for r in pts], [r["delta_z_mean"][0] for r in pts],
                         xerr=[_err(r["mouth_flux_up"][1]) for r in pts], yerr=[_err(r["delta_z_mean"][1]) for r in pts],
                         fmt=marker, label=WALLS[walls])
    axes[2].set_xlabel("upward flux through the mouth (grains/period)")
    axes[2].set_ylabel("Δz")
    for ax in axes:
        ax.legend()
    fig.tight_layout()
    names.append("findings_friction.png")
    fig.savefig(out_dir / names[-1], dpi=90)
    plt.close(fig)
    return names


def markdown(rows: list[dict], cost: dict, archive: Path, figs: list[str], fig_rel: str) -> str:
    lines = ["# Findings: the paper's closing conjecture", "",
             f"From `{archive.name}` ({cost['cases']} done cases, {cost['case_hours']:.2f} case-hours of wall "
             "time: divide by the workers for the study's cost on this machine). Written by "
             "`python3 -m vibrobed.studies.findings`; measurements as in docs/MEASUREMENTS.md, mean ± sem over "
             "replicas. A difference within 2 combined sem is called inconclusive.", "",
             "| grid point | " + " | ".join(c.replace("_", " ") for c in COLUMNS) + " |",
             "|---|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append(f"| {r['label']} | " + " | ".join(pm(r[c]) for c in COLUMNS) + " |")
    lines += ["", "## Half 1: the material inside is denser (and cooler) than outside", ""]
    for r in rows:
        d, s, v = compare(r["packing_fraction_inside"], r["packing_fraction_outside"])
        t, ts, tv = compare(r["granular_temperature_inside"], r["granular_temperature_outside"])
        lines.append(f"- {r['label']}: packing inside − outside {d:+.3g} ± {s:.2g} ({v}); "
                     f"temperature inside − outside {t:+.3g} ± {ts:.2g} ({tv})")
    lines += ["", "## Half 2: a smooth tube (no friction) raises the level inside", ""]
    by_key = {}
    for r in rows:
        p = dict(r["point"])
        walls = p.pop("tube.walls", None)
        by_key.setdefault(tuple(sorted(p.items())), {})[walls] = r
    for key, pair in by_key.items():
        if 0 in pair and 1 in pair:
            d, s, v = compare(pair[1]["delta_z_mean"], pair[0]["delta_z_mean"])
            label = ", ".join(f"{k}={val:g}" for k, val in key)
            lines.append(f"- {label}: Δz smooth − rough {d:+.3g} ± {s:.2g} ({v})")
    if not any(0 in p and 1 in p for p in by_key.values()):
        lines.append("- no grid point has both a rough and a smooth tube: inconclusive")
    lines += [""] + [f"![{f}]({fig_rel}/{f})" for f in figs] + [""]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.findings", description=__doc__.split("\n\n")[0])
    p.add_argument("archive", type=Path)
    p.add_argument("--out", type=Path, default=Path("docs/FINDINGS.md"))
    p.add_argument("--figures", type=Path, default=None, help="figure directory (default: OUT's dir / figures)")
    args = p.parse_args(argv)
    rows, cost = table(args.archive)
    fig_dir = args.figures or args.out.parent / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    figs = figures(rows, fig_dir)
    rel = fig_dir.relative_to(args.out.parent) if fig_dir.is_relative_to(args.out.parent) else fig_dir.resolve()
    args.out.write_text(markdown(rows, cost, args.archive, figs, str(rel)))
    print(f"wrote {args.out} and {len(figs)} figures in {fig_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
