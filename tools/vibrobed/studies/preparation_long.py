"""Do the two preparations meet? The long runs of campaigns/preparation_long.toml, for docs/PREPARATION.md §5.

Every done case's Δz series (one strobe a period, cases/delta_z) is cut into
blocks of BLOCK periods; per grid point the block means are averaged over the
replicas (mean ± sem over replicas, which are independent). Points that differ
only in the pre-shake are paired, and the gap (pre-shake minus none) is
followed block by block. The reading of the last block: the gap **closes**
when it is within 2 combined sems of 0 while the first window's was beyond 3,
it **stays** when it is still beyond 3, anything else is **inconclusive**; the
first window is the shipped scene's (periods 60-139), read from the same runs.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .. import archive as va
from ..stats import mean_sem
from .verdicts import code_label, combine_equal, letters, pm, pval, table, z_p

PRESHAKE_KEY = "init.preshake_periods"
BLOCK = 100
SHIPPED = (60, 140)  # the shipped scene's window, periods 60-139
LATE = 300  # the last LATE periods of a long run: the late state
FIGURE = "preparation_long.png"
MOVED_P = 0.01  # a point's late-minus-shipped change counts as a move below this p


def _blocks(path: str, block: int, need: str | None, shipped: tuple[int, int] = SHIPPED,
            late: int = LATE) -> tuple[dict, list[dict]]:
    """(run description, one entry per grid point with done cases: its axis values, drive, flags,
    Δz over the shipped window and in blocks of `block` periods, each [mean, sem] over replicas)."""
    with va.open_archive(path) as a:
        if need and need not in a.axes:
            raise va.ArchiveError(f"{path}: no axis {need}: not an archive of this study's campaign")
        series = np.asarray(a.case("delta_z"), dtype=float)
        periods = series.shape[1]
        if periods < shipped[1] + late or periods < block:
            raise va.ArchiveError(f"{path}: {periods} periods, too short for the shipped window, {late} late "
                                  "periods and one block")
        drive = a.grid_drive()
        agg = a.aggregates()
        points = []
        for g in range(a.grid_points):
            cases = a.cases_of(g)
            if not cases.size:
                continue
            per_case = lambda lo, hi: mean_sem(np.nanmean(series[cases, lo:hi], axis=1))[:2]  # noqa: E731
            points.append({"axes": a.grid_values(g), "gamma": float(drive["gamma"][g]),
                           "omega": float(drive["omega"][g]), "dc": float(drive["dc"][g]), "n": int(cases.size),
                           "failed": int(agg["failed"][g]), "flags": int(agg["flags"][g]),
                           "shipped": list(per_case(*shipped)), "late": list(per_case(periods - late, periods)),
                           "late_minus_shipped": list(mean_sem(
                               np.nanmean(series[cases, periods - late:periods], axis=1) -
                               np.nanmean(series[cases, shipped[0]:shipped[1]], axis=1))[:2]),
                           "blocks": [list(per_case(b * block, (b + 1) * block)) for b in range(periods // block)]})
        provenance = a.provenance()
    return {"archive": os.path.basename(path), "commit": code_label(provenance), "periods": periods, "block": block,
            "shipped": list(shipped), "late": late}, points


def numbers(path: str, block: int = BLOCK, shipped: tuple[int, int] = SHIPPED, late: int = LATE) -> dict:
    """Block means of Δz per grid point, paired by pre-shake (every other axis equal)."""
    run, points = _blocks(path, block, PRESHAKE_KEY, shipped, late)
    def other_axes(p):
        return tuple(sorted((k, str(v)) for k, v in p["axes"].items() if k != PRESHAKE_KEY))
    none = {other_axes(p): p for p in points if p["axes"][PRESHAKE_KEY] == 0}
    pairs = []
    for p in points:
        twin = none.get(other_axes(p))
        if p["axes"][PRESHAKE_KEY] == 0 or twin is None:
            continue
        pairs.append({"preshake": p["axes"][PRESHAKE_KEY], "shaken": p, "none": twin})
    return dict(run, pairs=pairs)


def gap(p: dict, b) -> tuple[float, float]:
    """Pre-shake minus none in block b, or over the shipped window for b = "shipped"."""
    pick = (lambda side: p[side]["shipped"]) if b == "shipped" else (lambda side: p[side]["blocks"][b])
    (m1, s1), (m2, s2) = pick("none"), pick("shaken")
    return m2 - m1, math.hypot(s1, s2)


def reading(p: dict) -> str:
    g0, s0 = gap(p, "shipped")
    g1, s1 = gap(p, len(p["none"]["blocks"]) - 1)
    if abs(g1) >= 3 * s1:
        return "stays"
    if abs(g1) < 2 * s1 and abs(g0) >= 3 * s0:
        return "closes"
    return "inconclusive"


def section(data: dict, rel: str) -> list[str]:
    """docs/PREPARATION.md §5 from the numbers."""
    pairs, block = data["pairs"], data["block"]
    blocks = len(pairs[0]["none"]["blocks"]) if pairs else 0
    lines = ["## 5. Do the two preparations meet?", "",
             f"`{data['archive']}` (code {data['commit']}), `campaigns/preparation_long.toml`: the ω 5, D_c 18 "
             f"points of §4 run for {data['periods']} periods instead of 140, "
             f"{pairs[0]['none']['n'] if pairs else 0} replicas per preparation. Δz in blocks of {block} "
             "periods (mean ± sem over the replicas); the gap is pre-shake minus none. A gap that closes was a "
             "transient; one that stays means two states that this window cannot tell apart from the true one.",
             ""]
    lo, hi = data["shipped"]
    header = ["point", "preparation", f"{lo}–{hi - 1} (shipped window)"] + [f"{b * block}–{(b + 1) * block - 1}"
                                                                           for b in range(blocks)]
    rows = []
    for p in pairs:
        for name, side in (("none", "none"), (f"pre-shake {p['preshake']:g}", "shaken")):
            rows.append([_point(p["shaken"]), name, pm(*p[side]["shipped"], 1)] + [pm(*v, 1) for v in p[side]["blocks"]])
        rows.append([_point(p["shaken"]), "**gap**"] + [f"{gap(p, b)[0]:+.1f} ± {gap(p, b)[1]:.1f}"
                                              for b in ["shipped", *range(blocks)]])
    lines += table(header, rows)
    lines += [f"![Δz in blocks of {block} periods, both preparations]({rel}/{FIGURE})", ""]
    verdicts = []
    for p in pairs:
        word = reading(p)
        g1, s1 = gap(p, blocks - 1)
        flags = letters(p["shaken"]["flags"]) + "/" + letters(p["none"]["flags"])
        g0, s0 = gap(p, "shipped")
        verdicts.append(f"at {_point(p['shaken'])} the gap **{word}**: {g0:+.1f} ± {s0:.1f} over the shipped window, "
                        f"{g1:+.1f} ± {s1:.1f} ({abs(g1) / s1:.1f} sem) in the last block (flags of the long window {lo}–"
                        f"{data['periods'] - 1}, pre-shake / none: {flags if flags != '/' else '–'})")
    if verdicts:
        lines += ["Reading (closes: the last block's gap within 2 sem of 0 after one beyond 3 sem over the "
                  "shipped window; stays: still beyond 3 sem; else inconclusive): " + "; ".join(verdicts) + ".",
                  ""]
    return lines


def figure(data: dict, fig_dir: Path) -> Path:
    from ..figures.common import setup_matplotlib

    plt = setup_matplotlib()
    pairs, block = data["pairs"], data["block"]
    fig, axes = plt.subplots(1, max(1, len(pairs)), figsize=(4.2 * max(1, len(pairs)), 3.4), sharey=True,
                             squeeze=False)
    for ax, p in zip(axes[0], pairs):
        for side, label, marker in (("none", "no pre-shake (the paper's)", "s"),
                                    ("shaken", f"pre-shake {p['preshake']:g} (shipped)", "o")):
            v = np.array(p[side]["blocks"], dtype=float)
            x = (np.arange(len(v)) + 0.5) * block
            ax.errorbar(x, v[:, 0], yerr=np.nan_to_num(v[:, 1]), marker=marker, ms=3, capsize=2, label=label)
        ax.axvspan(*data["shipped"], color="0.9", zorder=0, label="shipped window")
        ax.set_title(_point(p["shaken"]), fontsize=9)
        ax.set_xlabel("period")
    axes[0][0].set_ylabel(f"Δz, mean over {block}-period blocks")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig_dir.mkdir(parents=True, exist_ok=True)
    out = fig_dir / FIGURE
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def row_numbers(paths: list[str], block: int = BLOCK, shipped: tuple[int, int] = SHIPPED, late: int = LATE) -> dict:
    """Every grid point of long campaigns: the shipped window against the late periods of the same runs."""
    runs, points = [], []
    for path in paths:
        run, pts = _blocks(path, block, None, shipped, late)
        runs.append(run)
        points += pts
    if len({(r["periods"], tuple(r["shipped"]), r["late"]) for r in runs}) > 1:
        raise va.ArchiveError(f"{', '.join(paths)}: the archives differ in their periods")
    return {"runs": runs, "periods": runs[0]["periods"], "shipped": runs[0]["shipped"], "late": late,
            "points": points}


def _point(p: dict) -> str:
    where = f"Γ {p['gamma']:g}, ω {p['omega']:g}"
    dc = f"D_c {p['dc']:g}" if math.isfinite(p["dc"]) else ""
    if p["axes"].get("tube.columns") is False:
        return where + f", no tube (at the {dc} place)" if dc else where + ", no tube"
    return where + (f", {dc}" if dc else "")


def row_section(data: dict) -> list[str]:
    """docs/PREPARATION.md §6: is the shipped window the late state, point by point?"""
    lo, hi = data["shipped"]
    n, late = data["periods"], data["late"]
    pts = data["points"]
    omegas = " and ".join(f"{w:g}" for w in sorted({p["omega"] for p in pts}))
    runs = "; ".join(f"`{r['archive']}` (code {r['commit']})" for r in data["runs"])
    lines = [f"## 6. Is the shipped window long enough at ω {omegas}?", "",
             f"{runs}, `campaigns/window_omega*.toml`: grid points at ω {omegas} with the shipped preparation, "
             f"run for {n} periods, {pts[0]['n'] if pts else 0} replicas per point. "
             f"Per replica, Δz over the shipped window ({lo}–{hi - 1}) and over the last {late} periods "
             f"({n - late}–{n - 1}); the change is late minus shipped, mean ± sem over the replicas (paired, the "
             "same runs). The no-tube controls measure at the tube's place (docs/SCENES.md).", ""]
    rows = []
    moved = []
    for p in pts:
        d, e = p["late_minus_shipped"]
        pv = z_p(d, e, p["n"] - 1)  # the paired changes of n replicas: Student, n - 1 dof
        rows.append([_point(p), pm(*p["shipped"]), pm(*p["late"]), f"{d:+.2f} ± {e:.2f}", pval(pv),
                     letters(p["flags"]) or "–"])
        if math.isfinite(pv) and pv < MOVED_P:
            moved.append(f"{_point(p)} ({d:+.1f} ± {e:.1f})")
    header = ["point", f"Δz, {lo}–{hi - 1}", f"Δz, {n - late}–{n - 1}", "change", "p", f"flags ({lo}–{n - 1})"]
    lines += table(header, rows)
    chance = f"with {len(pts)} points, {MOVED_P * len(pts):.2g} such are expected by chance alone"
    if moved:
        lines += [f"Δz moves after the shipped window at p < {MOVED_P:g} (Student, n − 1 dof) at {len(moved)} "
                  f"of {len(pts)} points ({chance}): {'; '.join(moved)}. There the shipped window measures a "
                  "transient, and its Δz is not the late state's; the size of the change says whether it "
                  "matters.", ""]
    else:
        lines += [f"At none of the {len(pts)} points does Δz move after the shipped window at p < {MOVED_P:g} "
                  f"({chance}).", ""]
    # Pooled by kind of point: a common drift that no single point resolves.
    groups = {}
    for p in pts:
        kind = f"ω {p['omega']:g}, " + ("no tube" if p["axes"].get("tube.columns") is False else
                                         f"tube, D_c {p['dc']:g}" if math.isfinite(p["dc"]) else "no tube")
        d, e = p["late_minus_shipped"]
        groups.setdefault(kind, []).append({"estimate": d, "se": e, "n": p["n"]})
    pooled = []
    for kind, changes in sorted(groups.items()):
        mean, se, pv, dof = combine_equal(changes)
        down = sum(1 for c in changes if c["estimate"] < 0)
        pooled.append([kind, str(len(changes)), f"{down} / {len(changes) - down}", pm(mean, se),
                       f"{dof:.0f}" if math.isfinite(dof) else "–", pval(pv)])
    header = ["points", "n", "moving down / up", "pooled change (equal weights)", "dof", "p"]
    lines += ["Pooled over the points of one kind: the points' changes averaged with equal weights, "
              "the se from their sems (Student, Welch-Satterthwaite dof). Each sem comes from only "
              f"{pts[0]['n'] if pts else 0} replicas, so an inverse-variance pool would give most of the weight "
              "to whichever sem came out small by chance.", ""] + table(header, pooled)
    return lines
