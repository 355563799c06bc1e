"""The paper's Δz figure (Maeno 1995, Fig. "Δz") for any campaign: Δz =
z_i − z_o against one key (default the tube width Dc), one panel per value of
another (default Γ), one series per combination of the rest (ω: the paper's
markers ◇ ω=3, + ω=4, □ ω=5), error bars = standard error over the seed
replicas of each grid point.

    vibrobed-plot delta-z ARCHIVE [--x KEY] [--panels KEY] [--out FILE.png] [--describe]

Only done cases count. The aggregates come from /aggregates when they match
the case rows, else they are computed from the done cases (partial archives).
"""

from __future__ import annotations

import argparse
import os
import textwrap

import numpy as np

from .. import cli
from ..archive import Archive, format_number
from .common import axis_label, distinct, layout, point_values, same, save_figures, setup_matplotlib

OMEGA_MARKERS = {3.0: "D", 4.0: "P", 5.0: "s"}
OMEGA_SYMBOLS = {3.0: "◇", 4.0: "+", 5.0: "□"}
OTHER_MARKERS = ["o", "^", "v", "x", "*", "<", ">"]
X_LABELS = {"tube.dc": "tube width Dc (centre lines, length units)", "drive.gamma": "Γ = a ω² / g",
            "drive.omega": "ω (1/time)"}


def delta_z_points(a: Archive, x: str | None = None, panels: str | None = None) -> list[dict]:
    """One entry per grid point with done cases: its x, panel and series values,
    gamma, omega, dc, mean, sem, n, done and the replicas' values."""
    lay = layout(a, x, panels)
    agg = a.aggregates()
    vals = point_values(a)
    dzcase = a.case("delta_z_mean")
    pts = []
    for g in range(a.grid_points):
        cases = a.cases_of(g)
        if cases.size == 0:
            continue
        pts.append({
            "grid": g, "gamma": vals["drive.gamma"][g], "omega": vals["drive.omega"][g], "dc": vals["tube.dc"][g],
            "x": vals[lay["x"]][g], "panel": vals[lay["panels"]][g],
            "series": tuple((k, float(vals[k][g])) for k in lay["series"]),
            "mean": float(agg["delta_z_mean"][g]), "sem": float(agg["delta_z_sem"][g]),
            "n": int(agg["delta_z_n"][g]), "done": int(agg["done"][g]),
            "replicas": [float(v) for v in dzcase[cases]],
        })
    return pts


def _series_label(series: tuple) -> str:
    parts = []
    for k, v in series:
        if k == "drive.omega":
            parts.insert(0, f"{OMEGA_SYMBOLS.get(v, '')} ω = {format_number(v)}".strip())
        else:
            parts.append(f"{axis_label(k)}={format_number(v)}")
    if len(parts) > 1:
        return f"{parts[0]} ({', '.join(parts[1:])})"
    return parts[0] if parts else ""


def _marker(series: tuple, omegas: list[float]) -> str:
    w = dict(series).get("drive.omega", float("nan"))
    for known, m in OMEGA_MARKERS.items():
        if same(w, known):
            return m
    others = [v for v in omegas if not any(same(v, k) for k in OMEGA_MARKERS)]
    return OTHER_MARKERS[(others.index(w) if w in others else 0) % len(OTHER_MARKERS)]


def make_figure(a: Archive, show_replicas: bool = True, x: str | None = None, panels: str | None = None):
    plt = setup_matplotlib()
    lay = layout(a, x, panels)
    vals = point_values(a)
    panel_values = distinct(vals[lay["panels"]]) or [float("nan")]
    pts = delta_z_points(a, lay["x"], lay["panels"])
    all_series = sorted({p["series"] for p in pts})
    omegas = distinct(vals["drive.omega"])
    xs = [v for v in distinct(vals[lay["x"]]) if np.isfinite(v)]
    step = min(np.diff(xs)) if len(xs) > 1 else 1.0
    offset = {s: (k - (len(all_series) - 1) / 2) * 0.06 * step for k, s in enumerate(all_series)}

    n = len(panel_values)
    fig, axes = plt.subplots(1, n, figsize=(max(4.2, 3.6 * n + 0.8), 4.0), sharey=True, squeeze=False)
    axes = axes[0]
    letters = "abcdefghijklmnopqrstuvwxyz"
    for k, (ax, pv) in enumerate(zip(axes, panel_values)):
        mine = [p for p in pts if same(p["panel"], pv)]
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        for s_idx, series in enumerate(all_series):
            line = sorted((p for p in mine if p["series"] == series), key=lambda p: p["x"])
            if not line:
                continue
            colour = f"C{s_idx % 10}"
            marker = _marker(series, omegas)
            px = np.array([p["x"] for p in line], dtype=float)
            px = np.where(np.isfinite(px), px, 0.0) + offset[series]
            y = np.array([p["mean"] for p in line])
            err = np.array([p["sem"] if np.isfinite(p["sem"]) else 0.0 for p in line])
            filled = marker == "P"
            ax.errorbar(px, y, yerr=err, fmt=marker, ms=7 if marker != "P" else 8, color=colour,
                        mfc=colour if filled else "none", mew=1.4, capsize=3, lw=1.0, label=_series_label(series),
                        zorder=3)
            if len(line) > 1:
                ax.plot(px, y, color=colour, lw=0.7, alpha=0.45, zorder=2)
            for p, xx, yy in zip(line, px, y):
                if p["n"] < a.replicas and np.isfinite(yy):  # fewer replicas than planned
                    ax.annotate(f"n={p['n']}", (xx, yy), xytext=(6, 4), textcoords="offset points",
                                fontsize=7, color=colour)
            if show_replicas:
                rx, ry = [], []
                for p, xx in zip(line, px):
                    rx += [xx] * len(p["replicas"])
                    ry += p["replicas"]
                ax.plot(rx, ry, ".", color=colour, ms=3, alpha=0.35, zorder=1)
        if not mine:
            ax.text(0.5, 0.5, "no case done yet", transform=ax.transAxes, ha="center", va="center", color="0.4")
        name = axis_label(lay["panels"])
        ttl = f"({letters[k % 26]}) {name} = {format_number(pv)}" if np.isfinite(pv) else f"{name}: none"
        ax.set_title(ttl + (" — partial" if a.partial else ""))
        ax.set_xlabel(X_LABELS.get(lay["x"], lay["x"]))
        if xs:
            ax.set_xticks(xs)
            pad = 0.25 * step
            ax.set_xlim(min(xs) - pad, max(xs) + pad)
        ax.grid(True, alpha=0.25)
        if mine:
            ax.legend(loc="best", frameon=True, framealpha=0.85)
    axes[0].set_ylabel("Δz = z_i − z_o (length units; grain Ø 6)")
    sup = f"Δz against {axis_label(lay['x'])} — campaign '{a.campaign_name}'"
    if a.partial:
        sup += f" — {a.partial_label()}"
    fig.suptitle(sup, fontsize=10, color="firebrick" if a.partial else "black")
    agg_src = a.aggregates()["source"]
    reps = f"{a.replicas} replica" + ("s" if a.replicas != 1 else "")
    note = (f"marker: mean over done replicas ({reps} per point); bar: ± sem (none when n = 1); "
            f"dots: single replicas; series offset in x for legibility; aggregates: {agg_src}")
    width_chars = int(fig.get_figwidth() * 16)
    fig.text(0.5, 0.01, textwrap.fill(note, width_chars), ha="center", va="bottom", fontsize=7, color="0.35")
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    return fig


def caption(a: Archive) -> str:
    lay = layout(a)
    series = ", ".join(axis_label(k) for k in lay["series"])
    extra = " (◇ ω=3, + ω=4, □ ω=5 as in the paper)" if lay["series"] == ["drive.omega"] else ""
    return (f"Δz = z_i − z_o against {axis_label(lay['x'])}, one panel per {axis_label(lay['panels'])}, "
            f"one series per {series}{extra}; bars: sem over the done replicas.")


def main(argv=None, prog: str | None = None) -> int:
    p = argparse.ArgumentParser(prog=prog, description="Δz against one key, a panel per another "
                                "(default: the paper's Δz figure, Dc on x, a panel per Γ, a marker per ω).")
    p.add_argument("archive", help="vibrobed archive (.h5)")
    p.add_argument("--out", default=None, help="output PNG (default: ARCHIVE without .h5 + _delta_z.png)")
    p.add_argument("--x", default=None, metavar="KEY", help="key on the x axis (an axis key, or drive.gamma, "
                   "drive.omega, tube.dc)")
    p.add_argument("--panels", default=None, metavar="KEY", help="key with one panel per value")
    p.add_argument("--no-replicas", action="store_true", help="do not draw the single replicas")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the figure on stdout")
    args = p.parse_args(argv)
    a = cli.open_or_exit(args.archive)
    out = args.out or os.path.splitext(args.archive)[0] + "_delta_z.png"
    with a:
        try:
            lay = layout(a, args.x, args.panels)
        except ValueError as e:
            cli.fail(str(e))
        fig = make_figure(a, show_replicas=not args.no_replicas, x=lay["x"], panels=lay["panels"])
        save_figures([(out, fig)], args.describe, partial=a.partial, layout=lay,
                     points=delta_z_points(a, lay["x"], lay["panels"]))
    return 0
