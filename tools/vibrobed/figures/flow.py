"""The paper's flow figure (Maeno 1995, "Flow patterns and its strength (I)"):
the convective flow field J = (flow_jx, flow_jz) per cell, averaged over the
done replicas, as arrows in the vessel frame, with the vessel and tube outline
and the convection strength I (mean ± sem over replicas) in each panel title.
One figure per tube width Dc; in each a grid of panels, columns and rows by
two of the other swept keys (the paper's grid: columns Γ, rows ω, its panels
(a)–(i); a grains.count × contact.gamma campaign: columns grains.count, rows
contact.gamma), further swept keys side by side.

    vibrobed-plot flow ARCHIVE [--out PREFIX] [--describe]

writes PREFIX_dc30.png, PREFIX_dc24.png, ... (PREFIX_notube.png without a tube).
"""

from __future__ import annotations

import argparse
import textwrap

import numpy as np

from .. import cli
from ..archive import Archive, Geometry, format_mean_sem, format_number
from .common import PAPER_KEYS, axis_label, output_prefix, point_values, save_figures, setup_matplotlib, value_text

CELL = 6.0  # flow cell size, 2 Rc (docs/MODEL.md §7.2)


def mean_flow(a: Archive, g: int):
    """Mean (jx, jz) over the done replicas of grid point g with a finite
    field, and the number used; None if there is none."""
    jx, jz, n = None, None, 0
    for c in a.cases_of(g):
        x = np.asarray(a.case_row("flow_jx", int(c)), dtype=float)
        z = np.asarray(a.case_row("flow_jz", int(c)), dtype=float)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            continue
        jx = x if jx is None else jx + x
        jz = z if jz is None else jz + z
        n += 1
    if n == 0:
        return None
    return jx / n, jz / n, n


def draw_vessel(ax, geo: Geometry, top: float) -> None:
    """Vessel (side walls and bottom, centre lines) and tube columns."""
    kw = dict(color="0.35", lw=2.0, solid_capstyle="butt", zorder=1)
    ax.plot([0, 0, geo.width, geo.width], [geo.height, 0, 0, geo.height], **kw)
    if geo.tube:
        for x in geo.tube_columns():
            ax.plot([x, x], [geo.hs, geo.hs + geo.hc], color="tab:red", lw=2.0, alpha=0.7, zorder=1)


def panel_keys(a: Archive) -> tuple[str, str]:
    """(column key, row key) of the panels in each Dc figure: Γ and ω when
    swept or not at all, else the first two swept keys other than Dc (Γ or ω
    fill in for a missing one)."""
    swept = [k for k in a.axes if k != "tube.dc"]
    others = [k for k in swept if k not in PAPER_KEYS]
    cols = [k for k in swept if k in ("drive.gamma", "drive.omega")] + others
    picked = []
    for k in cols + ["drive.gamma", "drive.omega"]:
        if k not in picked:
            picked.append(k)
    col, row = picked[0], picked[1]
    if "drive.omega" == col and "drive.gamma" == row:  # the paper's orientation
        col, row = row, col
    return col, row


def flow_groups(a: Archive) -> dict:
    """{dc (NaN: no tube): {(column value, row value): [grid points]}} over all grid points."""
    vals = point_values(a)
    col, row = panel_keys(a)
    groups: dict = {}
    for g in range(a.grid_points):
        dc = float(vals["tube.dc"][g])
        key = round(dc, 9) if np.isfinite(dc) else float("nan")
        groups.setdefault(key, {}).setdefault((float(vals[col][g]), float(vals[row][g])), []).append(g)
    return groups


def make_figures(a: Archive) -> list[tuple[str, object]]:
    """[(suffix, figure)], one per Dc."""
    plt = setup_matplotlib()
    col_key, row_key = panel_keys(a)
    agg = a.aggregates()
    wp = a.case("window_periods")
    figures = []
    groups = flow_groups(a)
    for dc in sorted(groups, key=lambda d: (np.isnan(d), -d if not np.isnan(d) else 0)):
        panels = groups[dc]
        gammas = sorted({k[0] for k in panels})  # column values
        omegas = sorted({k[1] for k in panels})  # row values
        # Fields first, for a common arrow scale within the figure.
        fields = {}
        for key, gs in panels.items():
            for g in gs:
                fields[g] = mean_flow(a, g)
        mags = np.concatenate([np.hypot(f[0], f[1]).ravel() for f in fields.values() if f is not None] or [np.zeros(1)])
        mags = mags[mags > 0]
        ref = float(np.percentile(mags, 95)) if mags.size else 1.0
        ref = ref if ref > 0 else 1.0
        # An arrow of length `ref` spans 0.9 of a cell.
        scale = ref / (0.9 * CELL)
        first = a.cases_of(next(iter(panels.values()))[0], done_only=False)
        geo0 = a.geometry(int(first[0])) if first.size else a.geometry()
        top = max(a.flow_nz * CELL, (geo0.hs + geo0.hc) if geo0.tube else geo0.height) + 4
        extra = max(len(v) for v in panels.values())  # grid points sharing (Γ, ω): other swept axes
        nrow, ncol = len(omegas), len(gammas) * extra
        panel_w = 2.6
        fig, axes = plt.subplots(nrow, ncol, figsize=(max(5.0, panel_w * ncol + 0.6), (panel_w * top / (geo0.width + 8) + 0.6) * nrow + 1.6),
                                 squeeze=False, sharex=True, sharey=True)
        for r, w in enumerate(omegas):
            for cg, gamma in enumerate(gammas):
                gs = panels.get((gamma, w), [])
                for e in range(extra):
                    ax = axes[r][cg * extra + e]
                    ax.set_aspect("equal")
                    ax.set_xlim(-4, geo0.width + 4)
                    ax.set_ylim(-4, top)
                    if e >= len(gs):
                        ax.set_visible(False)
                        continue
                    g = gs[e]
                    cases = a.cases_of(g, done_only=False)
                    geo = a.geometry(int(cases[0])) if cases.size else geo0
                    draw_vessel(ax, geo, top)
                    f = fields[g]
                    label = f"{value_text(col_key, gamma)}, {value_text(row_key, w)}"
                    if extra > 1:
                        label = a.grid_label(g)
                    done = a.cases_of(g)
                    if f is None:
                        ax.text(0.5, 0.5, "no case done yet" if done.size == 0 else "no flow field",
                                transform=ax.transAxes, ha="center", va="center", color="0.3",
                                bbox=dict(facecolor="white", edgecolor="0.7", boxstyle="round"))
                        ax.set_title(label + (" — partial" if a.partial else ""))
                        continue
                    jx, jz, n = f
                    i = (np.arange(a.flow_nx) + 0.5) * CELL
                    j = (np.arange(a.flow_nz) + 0.5) * CELL
                    X, Z = np.meshgrid(i, j)
                    keep = np.hypot(jx, jz) > 0
                    ax.quiver(X[keep], Z[keep], jx[keep], jz[keep], angles="xy", scale_units="xy", scale=scale,
                              pivot="mid", width=0.008, headwidth=3.5, headlength=4, headaxislength=3.5,
                              minlength=0.3, color="black", zorder=3)
                    m, s, k = agg["I_mean"][g], agg["I_sem"][g], agg["I_n"][g]
                    wins = sorted({int(v) for v in wp[done] if v > 0})
                    win = f", {wins[0]} periods" if len(wins) == 1 else ""
                    title = f"{label}\nI = {format_mean_sem(m, s, int(k), digits=4)}{win}"
                    if a.partial:
                        title += " — partial"
                    ax.set_title(title)
                    ax.grid(False)
                if r == nrow - 1:
                    for e in range(extra):
                        axes[r][cg * extra + e].set_xlabel("x (vessel frame)")
            axes[r][0].set_ylabel("z (vessel frame)")
        # Reference arrow.
        vis = [ax for ax in axes.ravel() if ax.get_visible() and ax.collections]
        if vis:
            q = vis[0].collections[0]
            vis[0].quiverkey(q, 0.03, 0.12 / fig.get_figheight(), ref, f"{format_number(ref, 2)} grains (net crossings)",
                             labelpos="E", coordinates="figure", fontproperties={"size": 7.5})
        dctext = f"Dc = {format_number(dc)}" if not np.isnan(dc) else "no tube"
        sup = f"Flow field, {dctext} — campaign '{a.campaign_name}'"
        if col_key != "drive.gamma" or row_key != "drive.omega":
            sup += f"\ncolumns {axis_label(col_key)}, rows {axis_label(row_key)}"
        if a.partial:
            sup += f" — {a.partial_label()}"
        fig.suptitle(sup, fontsize=10, color="firebrick" if a.partial else "black")
        note = ("arrows: net face crossings per cell over the measurement window, J = ((F_l+F_r)/2, (F_b+F_t)/2), "
                "mean over the done replicas, cells 6 × 6; grey: vessel centre lines; red: tube (static in the lab, "
                "drawn at the mean vessel position)")
        fig.text(0.5, 0.32 / fig.get_figheight(), textwrap.fill(note, int(fig.get_figwidth() * 15)), ha="center", va="bottom",
                 fontsize=6.5, color="0.35")
        top_margin = 0.2 + 0.15 * (sup.count("\n") + 1)  # inches for the (wrapped) suptitle
        fig.tight_layout(rect=(0, 0.85 / fig.get_figheight(), 1, 1 - top_margin / fig.get_figheight()))
        suffix = f"dc{format_number(dc)}".replace(".", "p") if not np.isnan(dc) else "notube"
        figures.append((suffix, fig))
    return figures


def main(argv=None, prog: str | None = None) -> int:
    p = argparse.ArgumentParser(prog=prog, description="Flow-field arrows and I per panel, one figure per Dc.")
    p.add_argument("archive", help="vibrobed archive (.h5)")
    p.add_argument("--out", default=None, help="output prefix (default: ARCHIVE without .h5 + _flow); "
                                               "writes PREFIX_dcNN.png")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the figures on stdout")
    args = p.parse_args(argv)
    a = cli.open_or_exit(args.archive)
    prefix = output_prefix(args.out, args.archive, "_flow")
    with a:
        col, row = panel_keys(a)
        save_figures(((f"{prefix}_{suffix}.png", fig) for suffix, fig in make_figures(a)), args.describe,
                     partial=a.partial, columns=col, rows=row)
    return 0
