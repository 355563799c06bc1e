#!/usr/bin/python3
"""The paper's Δz figure (Maeno 1995, Fig. "Δz"): Δz = z_i − z_o against the
tube width Dc, one panel per Γ, one marker per ω (◇ ω=3, + ω=4, □ ω=5),
error bars = standard error over the seed replicas of each grid point.

    tools/plot_delta_z.py ARCHIVE [--out FILE.png] [--describe]

Only done cases count. The aggregates come from /aggregates when they match
the case rows, else they are computed from the done cases (partial archives).
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vibrobed_archive as va  # noqa: E402

OMEGA_MARKERS = {3.0: "D", 4.0: "P", 5.0: "s"}
OMEGA_SYMBOLS = {3.0: "◇", 4.0: "+", 5.0: "□"}
OTHER_MARKERS = ["o", "^", "v", "x", "*", "<", ">"]
MAIN_AXES = ("drive.gamma", "drive.omega", "tube.dc")


def _marker(omega: float, others: list[float]) -> str:
    for w, m in OMEGA_MARKERS.items():
        if abs(omega - w) < 1e-9:
            return m
    return OTHER_MARKERS[others.index(omega) % len(OTHER_MARKERS)]


def delta_z_points(a: va.Archive) -> list[dict]:
    """One entry per grid point with done cases: gamma, omega, dc, extra axes,
    mean, sem, n, the replicas' values."""
    agg = a.aggregates()
    drive = a.grid_drive()
    dzcase = a.case("delta_z_mean")
    extra_keys = [k for k in a.axes if k not in MAIN_AXES]
    pts = []
    for g in range(a.grid_points):
        cases = a.cases_of(g)
        if cases.size == 0:
            continue
        gd = a.grid_dict(g)
        pts.append({
            "grid": g, "gamma": drive["gamma"][g], "omega": drive["omega"][g], "dc": drive["dc"][g],
            "extra": tuple((k, gd[k]) for k in extra_keys),
            "mean": float(agg["delta_z_mean"][g]), "sem": float(agg["delta_z_sem"][g]),
            "n": int(agg["delta_z_n"][g]), "done": int(agg["done"][g]),
            "replicas": [float(v) for v in dzcase[cases]],
        })
    return pts


def make_figure(a: va.Archive, show_replicas: bool = True):
    plt = va.setup_matplotlib()
    drive = a.grid_drive()
    gammas = sorted({float(v) for v in drive["gamma"] if np.isfinite(v)}) or [float("nan")]
    pts = delta_z_points(a)
    omegas = sorted({p["omega"] for p in pts} | {float(v) for v in drive["omega"] if np.isfinite(v)})
    other_omegas = [w for w in omegas if not any(abs(w - k) < 1e-9 for k in OMEGA_MARKERS)]
    extras = sorted({p["extra"] for p in pts})
    dcs = sorted({float(v) for v in drive["dc"] if np.isfinite(v)})
    offset = {w: (k - (len(omegas) - 1) / 2) * 0.35 for k, w in enumerate(omegas)}
    if len(omegas) == 1:
        offset = {omegas[0]: 0.0}

    n = len(gammas)
    fig, axes = plt.subplots(1, n, figsize=(max(4.2, 3.6 * n + 0.8), 4.0), sharey=True, squeeze=False)
    axes = axes[0]
    letters = "abcdefghijklmnopqrstuvwxyz"
    for k, (ax, gamma) in enumerate(zip(axes, gammas)):
        mine = [p for p in pts if (np.isnan(gamma) and np.isnan(p["gamma"])) or p["gamma"] == gamma]
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        for w in omegas:
            for e_idx, extra in enumerate(extras):
                series = sorted((p for p in mine if p["omega"] == w and p["extra"] == extra), key=lambda p: p["dc"])
                if not series:
                    continue
                colour = f"C{omegas.index(w) if len(extras) == 1 else e_idx}"
                marker = _marker(w, other_omegas)
                x = np.array([p["dc"] for p in series]) + offset[w]
                y = np.array([p["mean"] for p in series])
                err = np.array([p["sem"] if np.isfinite(p["sem"]) else 0.0 for p in series])
                sym = OMEGA_SYMBOLS.get(w, "")
                label = f"{sym} ω = {va.format_number(w)}".strip()
                if extra:
                    label += " (" + ", ".join(f"{va.AXIS_LABELS.get(kk, kk)}={va.format_number(vv)}"
                                              for kk, vv in extra) + ")"
                filled = marker == "P"
                ax.errorbar(x, y, yerr=err, fmt=marker, ms=7 if marker != "P" else 8, color=colour,
                            mfc=colour if filled else "none", mew=1.4, capsize=3, lw=1.0, label=label,
                            zorder=3)
                if len(series) > 1:
                    ax.plot(x, y, color=colour, lw=0.7, alpha=0.45, zorder=2)
                for p, xx, yy in zip(series, x, y):
                    if p["n"] < a.replicas and np.isfinite(yy):  # fewer replicas than planned
                        ax.annotate(f"n={p['n']}", (xx, yy), xytext=(6, 4), textcoords="offset points",
                                    fontsize=7, color=colour)
                if show_replicas:
                    rx, ry = [], []
                    for p, xx in zip(series, x):
                        rx += [xx] * len(p["replicas"])
                        ry += p["replicas"]
                    ax.plot(rx, ry, ".", color=colour, ms=3, alpha=0.35, zorder=1)
        if not mine:
            ax.text(0.5, 0.5, "no case done yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
        ttl = f"({letters[k % 26]}) Γ = {va.format_number(gamma)}" if np.isfinite(gamma) else "Γ: none"
        ax.set_title(ttl + (" — partial" if a.partial else ""))
        ax.set_xlabel("tube width Dc (centre lines, length units)")
        if dcs:
            ax.set_xticks(dcs)
            ax.set_xlim(min(dcs) - 4, max(dcs) + 4)
        ax.grid(True, alpha=0.25)
        if mine:
            ax.legend(loc="best", frameon=True, framealpha=0.85)
    axes[0].set_ylabel("Δz = z_i − z_o (length units; grain Ø 6)")
    sup = f"Δz against tube width — campaign '{a.campaign_name}'"
    if a.partial:
        sup += f" — {a.partial_label()}"
    fig.suptitle(sup, fontsize=10, color="firebrick" if a.partial else "black")
    agg_src = a.aggregates()["source"]
    reps = f"{a.replicas} replica" + ("s" if a.replicas != 1 else "")
    note = (f"marker: mean over done replicas ({reps} per point); bar: ± sem (none when n = 1); "
            f"dots: single replicas; points offset in Dc by ω for legibility; aggregates: {agg_src}")
    width_chars = int(fig.get_figwidth() * 16)
    fig.text(0.5, 0.01, textwrap.fill(note, width_chars), ha="center", va="bottom", fontsize=7, color="0.35")
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    return fig


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Δz against Dc, one panel per Γ, one marker per ω (paper's Δz figure).")
    p.add_argument("archive", help="vibrobed archive (.h5)")
    p.add_argument("--out", default=None, help="output PNG (default: ARCHIVE without .h5 + _delta_z.png)")
    p.add_argument("--no-replicas", action="store_true", help="do not draw the single replicas")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the figure on stdout")
    args = p.parse_args(argv)
    a = va.open_or_exit(args.archive)
    out = args.out or os.path.splitext(args.archive)[0] + "_delta_z.png"
    with a:
        fig = make_figure(a, show_replicas=not args.no_replicas)
        va.save_figures([(out, fig)], args.describe, partial=a.partial, points=delta_z_points(a))
    return 0


if __name__ == "__main__":
    sys.exit(main())
