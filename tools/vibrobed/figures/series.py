"""Stroboscopic time series of every case: the surface levels z_i (inside the
tube) and z_o (outside), and Δz = z_i − z_o, small multiples with one row per
grid point and one column per replica. The transient before the measurement
window is shaded; the dashed line is the window mean delta_z_mean.

    vibrobed-plot series ARCHIVE [--out PREFIX] [--rows N] [--describe]

writes PREFIX_p1.png, PREFIX_p2.png, ... (N grid points per page, default 6).
Cases that are not done are left empty with their status.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from .. import archive as va
from .. import cli
from .common import output_prefix, save_figures, setup_matplotlib

MAX_COLUMNS = 8


def make_figures(a: va.Archive, rows_per_page: int = 6) -> list[object]:
    plt = setup_matplotlib()
    from matplotlib.lines import Line2D

    status = a.status
    gi = a.case("grid_index").astype(int)
    rep = a.case("replica").astype(int)
    t_all = np.asarray(a.case("strobe_time"), dtype=float).reshape(a.n_cases, -1)
    zi_all = np.asarray(a.case("z_inside"), dtype=float).reshape(a.n_cases, -1)
    zo_all = np.asarray(a.case("z_outside"), dtype=float).reshape(a.n_cases, -1)
    dz_all = np.asarray(a.case("delta_z"), dtype=float).reshape(a.n_cases, -1)
    dzm = a.case("delta_z_mean")
    window = a.case("window_periods")
    omega = a.case("omega")
    reason = a.case("reason")
    ncol = max(1, min(a.replicas, MAX_COLUMNS))
    # One row per (grid point, block of MAX_COLUMNS replicas).
    rows = []
    for g in range(a.grid_points):
        cases = sorted(np.flatnonzero(gi == g), key=lambda c: rep[c])
        for k in range(0, max(1, len(cases)), ncol):
            rows.append((g, cases[k:k + ncol]))
    pages = max(1, math.ceil(len(rows) / rows_per_page))
    # Common y ranges over the done cases, so the panels compare.
    done = a.done
    def finite_range(v, pad):
        v = v[np.isfinite(v)]
        if v.size == 0:
            return None
        lo, hi = float(v.min()), float(v.max())
        d = max(hi - lo, 1e-9) * pad
        return lo - d, hi + d
    zr = finite_range(np.concatenate([zi_all[done].ravel(), zo_all[done].ravel()]), 0.08)
    dr = finite_range(dz_all[done].ravel(), 0.08)
    tr = finite_range(t_all[done].ravel(), 0.0)

    figures = []
    for page in range(pages):
        mine = rows[page * rows_per_page:(page + 1) * rows_per_page]
        fig = plt.figure(figsize=(2.3 * ncol + 1.2, 2.35 * len(mine) + 1.0))
        outer = fig.add_gridspec(len(mine), ncol, hspace=0.55, wspace=0.3, left=0.09 if ncol > 1 else 0.2,
                                 right=0.98, top=1 - 0.75 / fig.get_figheight(), bottom=(0.55 if ncol >= 3 else 0.75) / fig.get_figheight())
        for r, (g, cases) in enumerate(mine):
            for col in range(ncol):
                inner = outer[r, col].subgridspec(2, 1, height_ratios=(1.6, 1), hspace=0.08)
                ax_z = fig.add_subplot(inner[0])
                ax_d = fig.add_subplot(inner[1], sharex=ax_z)
                ax_z.tick_params(labelbottom=False, labelsize=7)
                ax_d.tick_params(labelsize=7)
                if col >= len(cases):
                    ax_z.set_visible(False)
                    ax_d.set_visible(False)
                    continue
                c = int(cases[col])
                title = f"case {c}, replica {rep[c]}"
                if col == 0:
                    title = f"{a.grid_label(g)}\n" + title
                if a.partial:
                    title += " — partial"
                ax_z.set_title(title, fontsize=7.5, loc="left")
                if zr:
                    ax_z.set_ylim(*zr)
                if dr:
                    ax_d.set_ylim(*dr)
                if tr:
                    ax_z.set_xlim(0, tr[1] * 1.02)
                if status[c] != a.status_code("done"):
                    text = a.status_name(status[c])
                    if reason[c]:
                        text += ": " + reason[c][:40]
                    ax_z.text(0.5, 0.5, text, transform=ax_z.transAxes, ha="center", va="center", fontsize=7,
                              color="firebrick" if status[c] == a.status_code("failed") else "0.4", wrap=True)
                    continue
                t, zi, zo, dz = t_all[c], zi_all[c], zo_all[c], dz_all[c]
                ok = np.isfinite(t)
                T = 2 * math.pi / omega[c] if omega[c] > 0 else float("nan")
                strobes = int(ok.sum())
                if window[c] > 0 and np.isfinite(T):
                    t0 = (strobes - int(window[c])) * T
                    for ax in (ax_z, ax_d):
                        ax.axvspan(0, t0, color="0.9", zorder=0, lw=0)
                    if np.isfinite(dzm[c]):
                        ax_d.plot([t0, t[ok][-1]], [dzm[c], dzm[c]], "--", color="black", lw=1.0)
                ax_z.plot(t[ok], zi[ok], ".-", color="tab:blue", lw=1.0, ms=3)
                ax_z.plot(t[ok], zo[ok], ".-", color="tab:orange", lw=1.0, ms=3)
                ax_d.axhline(0, color="0.6", lw=0.6)
                ax_d.plot(t[ok], dz[ok], ".-", color="black", lw=0.9, ms=3)
                if col == 0:
                    ax_z.set_ylabel("z (length)", fontsize=7.5)
                    ax_d.set_ylabel("Δz", fontsize=7.5)
                if r == len(mine) - 1 or (r + 1 < len(mine) and col >= len(mine[r + 1][1])):
                    ax_d.set_xlabel("time", fontsize=7.5)
        sup = f"Surface levels at each strobe — campaign '{a.campaign_name}'"
        if pages > 1:
            sup += f" (page {page + 1} of {pages})"
        if a.partial:
            sup += f" — {a.partial_label()}"
        fig.suptitle(sup, fontsize=10, color="firebrick" if a.partial else "black")
        handles = [Line2D([], [], color="tab:blue", marker=".", label="z_i (inside tube)"),
                   Line2D([], [], color="tab:orange", marker=".", label="z_o (outside)"),
                   Line2D([], [], color="black", marker=".", label="Δz = z_i − z_o"),
                   Line2D([], [], color="black", ls="--", label="window mean Δz"),
                   Line2D([], [], color="0.85", lw=6, label="transient (not measured)")]
        fig.legend(handles=handles, loc="lower center", ncol=5 if ncol >= 3 else 3, fontsize=7, frameon=False)
        figures.append(fig)
    return figures


def main(argv=None, prog: str | None = None) -> int:
    p = argparse.ArgumentParser(prog=prog, description="z_i, z_o and Δz time series of every case (small multiples).")
    p.add_argument("archive", help="vibrobed archive (.h5)")
    p.add_argument("--out", default=None, help="output prefix (default: ARCHIVE without .h5 + _series); "
                                               "writes PREFIX_p1.png, ...")
    p.add_argument("--rows", type=int, default=6, help="grid points per page (default 6)")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the figures on stdout")
    args = p.parse_args(argv)
    if args.rows < 1:
        p.error("--rows must be >= 1")
    a = cli.open_or_exit(args.archive)
    prefix = output_prefix(args.out, args.archive, "_series")
    with a:
        save_figures(((f"{prefix}_p{k + 1}.png", fig) for k, fig in enumerate(make_figures(a, args.rows))),
                        args.describe, partial=a.partial)
    return 0

