"""The paper campaign's answer: docs/RESULTS.md and its figures, from an archive.

campaigns/maeno1995.toml runs the paper's 3 x 3 x 3 grid (Γ, ω, D_c), each
point with the tube and as its no-tube control, with adaptive replicas. This
module reduces its archive to the numbers a reader needs (one JSON file,
docs/figures/paper_results.json), then writes docs/RESULTS.md and the figures
from those numbers alone:

    python3 -m vibrobed.studies.paper_results ARCHIVE --docs docs     # summarise, draw, write
    python3 -m vibrobed.studies.paper_results --docs docs --check     # RESULTS.md matches the JSON?

The JSON records the fingerprint of docs/figures/quick_aggregates.json (the
quick campaign's numbers, which the test readme_figures_current keeps equal to
a fresh run of the current code). When the physics changes, that file must be
redrawn, its fingerprint changes, and --check reports RESULTS.md as stale until
the paper campaign is run again.

Trend verdicts (docs/STATISTICS.md §5): each of the paper's claims is tested per
slice (e.g. Δz against D_c at each (Γ, ω)) by an inverse-variance weighted
slope with its standard error, and over all slices by their combined slope.
Grid points flagged for failures, drift or preparation memory are left out
and counted. A claim is "supported" when the combined slope has the paper's
sign at p < 0.01 and no slice has the opposite sign at p < 0.01; "mixed"
when slices have significant slopes of both signs; "contradicted" when the
combined slope has the opposite sign at p < 0.01; "inconclusive" otherwise.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    tomllib = None

from vibrobed.archive import AGGREGATE_FLAGS, open_archive
from vibrobed.studies.verdicts import (EXCLUDING_FLAGS, FLOOR_SYSTEMATIC, QUICK_NUMBERS, SIGNIFICANCE, check_current,
                                       fingerprint, letters, pm, pval, trend)

NUMBERS = "paper_results.json"
RUN_KEYS = ("init.preshake_periods", "init.preshake_gamma", "init.preshake_omega", "run.periods",
            "run.transient_periods", "run.dt", "grains.count")
INT_KEYS = ("delta_z_n", "done", "failed", "requested", "nonstationary", "flags")
CASE_DRIFT_CHANCE = 2 * 0.0026998  # two-sided P(|z| > 3), for delta z and for I
POINT_KEYS = ("delta_z_mean", "delta_z_sem", "delta_z_n", "I_mean", "I_sem", "done", "failed", "requested",
              "nonstationary", "delta_z_halves_p", "I_halves_p", "memory_slope", "memory_slope_se", "memory_p",
              "flags")
FLOOR_KEYS = ("I_noise_floor_mean", "I_excess_mean", "I_excess_sem")  # schema 3 (docs/STATISTICS.md §6)


def _finite(v):
    v = v.item() if hasattr(v, "item") else v
    return None if isinstance(v, float) and not math.isfinite(v) else v


# -- archive -> numbers ------------------------------------------------------
def summarise(archive: Path, quick_numbers: Path) -> dict:
    """The grid points with their aggregates, and what the campaign cost."""
    with open_archive(str(archive)) as a:
        grid = a.grid_frame()
        points = []
        for g, row in grid.iterrows():
            tube = bool(a.grid_values(g).get("tube.columns", True))  # stored as the index in [true, false]
            point = {"gamma": float(row["drive.gamma"]), "omega": float(row["drive.omega"]),
                     "dc": float(row["tube.dc"]), "tube": tube}
            point.update({k: _finite(row[k]) for k in POINT_KEYS})
            point.update({k: _finite(row[k]) if k in row else None for k in FLOOR_KEYS})
            point.update({k: int(point[k]) for k in INT_KEYS if point[k] is not None})
            decisions = a.adaptive_decisions()
            point["decision"] = decisions[g]["decision"] if decisions and decisions[g] else None
            points.append(point)
        attempts = a.attempts()
        runs = a.runs()
        prov = a.provenance()
        failures = [{"grid": f["grid"], "replica": f["replica"], "reason": f["reason"]} for f in a.failures()]
        counts = dict(a.counts)
        case_flags = {}
        for c in a.nonstationary_cases():
            for name in c["flags"]:
                case_flags[name] = case_flags.get(name, 0) + 1
        run = {k: a.scene_value(k) for k in RUN_KEYS}
        axes = {key: a.axis_values(key) or sorted({float(v) for v in a.grid_params[:, k]})
                for k, key in enumerate(a.axes)}
        try:
            adaptive = tomllib.loads(prov.get("campaign_text", "")).get("adaptive", {})
        except tomllib.TOMLDecodeError:
            adaptive = {}
    case_s = [r["wall_s"] for r in attempts if r.get("outcome_name") == "done" and math.isfinite(r["wall_s"])]
    wall = sum(max(0.0, r["end_time"] - r["start_time"]) for r in runs if r["end_time"] > 0)
    try:
        created = datetime.fromtimestamp(float(prov.get("created", "")), timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    except ValueError:
        created = prov.get("created", "")
    return {
        "archive": archive.name, "git_commit": prov.get("git_commit", ""), "created": created,
        "axes": axes, "adaptive": adaptive, "run": run, "case_flags": case_flags,
        "physics_fingerprint": fingerprint(quick_numbers),
        "ranks": max((r["ranks"] for r in runs), default=0),
        "wall_s": wall, "case_s_total": float(sum(case_s)),
        "case_s_median": float(np.median(case_s)) if case_s else None,
        "counts": counts, "failures": failures, "points": points,
    }


def same_seeds(first: Path, second: Path) -> int:
    """Cases of `second` whose seed equals that of the case with the same axis values and replica in `first`."""
    def seeds(path):
        with open_archive(str(path)) as a:
            params = np.asarray(a.case("params"), dtype=float).reshape(a.n_cases, -1)
            axes, seed, replica = list(a.axes), a.case("seed"), a.case("replica")
            return {(frozenset((k, params[c][i]) for i, k in enumerate(axes)), int(replica[c])): int(seed[c])
                    for c in range(a.n_cases)}
    a, b = seeds(first), seeds(second)
    return sum(1 for k, v in b.items() if a.get(k) == v)


# -- trends ------------------------------------------------------------------
def tube_effect(points: list[dict]) -> list[dict]:
    """Δz with the tube minus Δz of its no-tube control at the same place."""
    control = {(p["gamma"], p["omega"], p["dc"]): p for p in points if not p["tube"]}
    out = []
    for p in points:
        c = control.get((p["gamma"], p["omega"], p["dc"]))
        if not p["tube"] or c is None:
            continue
        ok = all(v is not None for v in (p["delta_z_mean"], p["delta_z_sem"], c["delta_z_mean"], c["delta_z_sem"]))
        mean = p["delta_z_mean"] - c["delta_z_mean"] if ok else math.nan
        sem = math.hypot(p["delta_z_sem"], c["delta_z_sem"]) if ok else math.nan
        out.append({"gamma": p["gamma"], "omega": p["omega"], "dc": p["dc"], "delta_z_mean": mean,
                    "delta_z_sem": sem, "flags": (p["flags"] or 0) | (c["flags"] or 0)})
    return out


CLAIMS = (  # (title, value, along, fixed, paper's sign, which points)
    ("Δz increases with the tube diameter D_c (at fixed Γ, ω)", "delta_z", "dc", ("gamma", "omega"), +1, "tube"),
    ("Δz decreases as ω increases (at fixed Γ, D_c)", "delta_z", "omega", ("gamma", "dc"), -1, "tube"),
    ("Convection I weakens as ω increases (at fixed Γ, D_c)", "I", "omega", ("gamma", "dc"), -1, "tube"),
    ("Convection above its noise floor, I − floor, weakens as ω increases", "I_excess", "omega", ("gamma", "dc"),
     -1, "tube"),
    ("The tube's own effect, Δz minus its control, increases with D_c", "delta_z", "dc", ("gamma", "omega"), +1,
     "effect"),
    ("The tube's own effect decreases as ω increases", "delta_z", "omega", ("gamma", "dc"), -1, "effect"),
)


def claims(summary: dict) -> list[dict]:
    tube = [p for p in summary["points"] if p["tube"]]
    effect = tube_effect(summary["points"])
    out = []
    has_floor = any(p.get("I_excess_mean") is not None for p in tube)
    for title, value, along, fixed, sign, which in CLAIMS:
        if value == "I_excess" and not has_floor:
            continue  # an archive before schema 3 has no noise floor
        pts = tube if which == "tube" else effect
        if which == "effect":
            pts = [dict(p, I_mean=None, I_sem=None) for p in pts]
        v = {"title": title, **trend(pts, value, along, fixed, sign)}
        if value == "I_excess" and floor_biased(tube):
            v["verdict"] = "not testable"  # the null itself is off: no trend of I − floor means anything
        out.append(v)
    return out


def floor_biased(points: list[dict]) -> bool:
    """The noise floor fails its own check: an unbiased floor leaves I − floor < −2 sem at about 2 % of the
    points by chance; more than 5 % of them (and more than one) means the floor is too high."""
    below = [p for p in points if p.get("I_excess_sem") and _below_floor(p)]
    return len(below) > max(1, 0.05 * len(points))


# -- numbers -> figures and text -------------------------------------------------
def draw(summary: dict, figures: Path) -> list[str]:
    """Δz against D_c and I against ω, one panel per Γ; returns the file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = summary["points"]
    gammas = sorted({p["gamma"] for p in pts})
    omegas = sorted({p["omega"] for p in pts})
    dcs = sorted({p["dc"] for p in pts})
    names = []

    def errorbars(ax, sel, x, value, **kw):
        sel = sorted(sel, key=lambda p: p[x])
        ys = [p[f"{value}_mean"] if p[f"{value}_mean"] is not None else np.nan for p in sel]
        es = [p[f"{value}_sem"] if p[f"{value}_sem"] is not None else np.nan for p in sel]
        if not np.any(np.isfinite(ys)):
            return  # nothing done here yet: no line
        es = np.nan_to_num(np.asarray(es, dtype=float), nan=0.0)  # no error bar where there is no sem
        ax.errorbar([p[x] for p in sel], ys, yerr=es, capsize=3, marker="o", ms=4, **kw)

    def per_gamma(name: str, ylabel: str, draw_panel) -> None:
        fig, axes = plt.subplots(1, len(gammas), figsize=(4 * len(gammas), 3.6), sharey=True, squeeze=False)
        for ax, gamma in zip(axes[0], gammas):
            draw_panel(ax, [p for p in pts if p["gamma"] == gamma])
            ax.set_title(f"Γ = {gamma:g}")
        axes[0][0].set_ylabel(ylabel)
        axes[0][-1].legend(fontsize=7)
        fig.tight_layout()
        names.append(name)
        fig.savefig(figures / name, dpi=110, metadata={"Software": None})
        plt.close(fig)

    def delta_z_panel(ax, mine):
        for k, omega in enumerate(omegas):
            sel = [p for p in mine if p["omega"] == omega]
            errorbars(ax, [p for p in sel if p["tube"]], "dc", "delta_z", color=f"C{k}", label=f"ω = {omega:g}")
            errorbars(ax, [p for p in sel if not p["tube"]], "dc", "delta_z", color=f"C{k}", ls="--", alpha=0.6,
                      label=f"ω = {omega:g}, no tube")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xlabel("D_c (distance of the tube columns)")

    def flow_panel(ax, mine):
        for k, dc in enumerate(dcs):
            errorbars(ax, [p for p in mine if p["dc"] == dc and p["tube"]], "omega", "I", color=f"C{k}",
                      label=f"D_c = {dc:g}")
        errorbars(ax, [p for p in mine if p["dc"] == dcs[-1] and not p["tube"]], "omega", "I", color="0.4",
                  ls="--", label="no tube")
        ax.set_xlabel("ω")
        ax.set_yscale("log")

    per_gamma("paper_delta_z.png", "Δz (inside − outside), ± sem", delta_z_panel)
    per_gamma("paper_flow.png", "convection I, ± sem", flow_panel)
    return names


def _values(key: str, v: list) -> str:
    def text(x):
        return ("true" if x else "false") if isinstance(x, bool) else (x if isinstance(x, str) else f"{x:g}")
    return "{" + ", ".join(text(x) for x in v) + "}"


def _replicas(adaptive: dict) -> str:
    if not adaptive:
        return "a fixed number per grid point"
    return (f"adaptive, {adaptive.get('min_replicas')} per grid point, then {adaptive.get('batch')} more at a "
            f"time while the sem of Δz exceeded {adaptive.get('target_sem_delta_z')}, up to "
            f"{adaptive.get('max_replicas')}")


def _in_words(v: dict) -> str:
    n = sum(1 for s in v["slices"] if math.isfinite(s["slope"]))
    combined = (f"the combined slope is {pm(v['combined'], v['combined_se'], 3)} (p {pval(v['combined_p'])})"
                if math.isfinite(v["combined"]) else "no slope could be estimated")
    sig = math.isfinite(v["combined_p"]) and v["combined_p"] < SIGNIFICANCE
    lean = ""
    if sig and v["verdict"] == "mixed":
        lean = ", on balance " + ("with" if v["combined"] * v["sign"] > 0 else "against") + " the paper"
    text = {"supported": "holds",
            "contradicted": "does not hold: the data show the opposite",
            "mixed": f"depends on where one looks{lean}",
            "inconclusive": "cannot be decided from these error bars",
            "not testable": "cannot be tested with this noise floor: I lies more than 2 sem below its own floor at "
                            "more points than chance allows, so the floor is biased high (see below)"}[v["verdict"]]
    return (f"*{v['title']}* {text}: {combined} over {n} slices; {v['agree']} of them agree with the paper "
            f"and {v['oppose']} oppose it on their own (p < {SIGNIFICANCE}).")


def _follow_up(summary: dict) -> list[str]:
    """The points rerun with a longer transient and window, beside the paper campaign's numbers."""
    f = summary.get("follow_up")
    if not f:
        return []
    base = {(p["gamma"], p["omega"], p["dc"], p["tube"]): p for p in summary["points"]}
    r, r0 = f["run"], summary["run"]
    L = ["", "## A longer window where the halves disagreed", "",
         f"The same cases ({f['same_seeds']} of {f['counts'].get('done', 0) + f['counts'].get('failed', 0)} seeds equal to the paper campaign's: the campaign seed, the axis values and the replica give them) rerun with periods "
         f"{r['run.periods']} and transient {r['run.transient_periods']} instead of {r0['run.periods']} and "
         f"{r0['run.transient_periods']} (archive `{f['archive']}`, "
         f"{_duration(f['wall_s'])} on the same machine). p(Δz), p(I): the window-halves test; memory: the p of "
         "the memory slope.", "",
         "| Γ | ω | D_c | tube | Δz, shipped window | p(Δz), p(I), memory | Δz, longer window | p(Δz), p(I), memory |",
         "|---|---|---|---|---|---|---|---|"]

    def checks(p):
        return f"{pval(p['delta_z_halves_p'])}, {pval(p['I_halves_p'])}, {pval(p['memory_p'])}"

    for p in sorted(f["points"], key=lambda p: (p["gamma"], p["omega"], -p["dc"], not p["tube"])):
        b = base.get((p["gamma"], p["omega"], p["dc"], p["tube"]))
        L.append(f"| {p['gamma']:g} | {p['omega']:g} | {p['dc']:g} | {'yes' if p['tube'] else 'no'} | "
                 + (f"{pm(b['delta_z_mean'], b['delta_z_sem'])} ({b['done']}) | {checks(b)} | " if b else "– | – | ")
                 + f"{pm(p['delta_z_mean'], p['delta_z_sem'])} ({p['done']}) | {checks(p)} |")
    flagged = [p for p in f["points"] if (p["flags"] or 0) & EXCLUDING_FLAGS]
    before = [b for b in (base.get((p["gamma"], p["omega"], p["dc"], p["tube"])) for p in f["points"])
              if b and (b["flags"] or 0) & EXCLUDING_FLAGS]
    moved = [p for p in f["points"] if (b := base.get((p["gamma"], p["omega"], p["dc"], p["tube"])))
             and None not in (p["delta_z_mean"], b["delta_z_mean"], p["delta_z_sem"], b["delta_z_sem"])
             and abs(p["delta_z_mean"] - b["delta_z_mean"]) > 2 * math.hypot(p["delta_z_sem"], b["delta_z_sem"])]
    L += ["", f"With the shipped window {len(before)} of these {len(f['points'])} points carry a drift, memory or "
          f"failure flag; with the longer one {len(flagged)}. Δz moved by more than two combined sems at "
          f"{len(moved)} of them" + (f" ({'; '.join(_where(p) for p in moved)})" if moved else "") + ". "
          "Where the longer window clears the flags and moves Δz, the shipped window is too short there, and "
          "the verdicts above, which leave the flagged points out, are the ones to quote."]
    return L


def _case_drift_reading(summary: dict, done: int) -> str:
    """What it means when single replicas fail the drift test far more often than chance."""
    drift = sum(n for name, n in summary["case_flags"].items() if name.endswith("drift"))
    if drift <= 3 * max(1.0, CASE_DRIFT_CHANCE * done):
        return ""
    return (f" The {drift} drift flags are far more than chance: single beds wander on times comparable to half "
            "the window, longer than the per-case sem (§1.1) can see from one window. That is why every error "
            "bar below is the spread over independent replicas (§2), which such wandering enters in full, and "
            "why the grid point's own halves test, over its replicas, is the one that decides.")


def _bounds_reading(tube: list[dict]) -> str:
    """Bounds that need no unbiased floor: where the floor is too high, I − floor is a lower bound of the
    convection, and I (E|flow + noise| ≥ |flow|) an upper bound. The slices (Γ, D_c) where the lower bound at
    the smallest ω exceeds the upper bound at the largest by more than 2 combined sem."""
    if not any(p.get("I_excess_mean") is not None for p in tube):
        return ""
    omegas = sorted({p["omega"] for p in tube})
    lo = {(p["gamma"], p["dc"]): p for p in tube if p["omega"] == omegas[0]}
    hi = {(p["gamma"], p["dc"]): p for p in tube if p["omega"] == omegas[-1]}
    pairs = [(lo[k], hi[k]) for k in lo if k in hi and None not in (lo[k]["I_excess_mean"], lo[k]["I_excess_sem"],
                                                                     hi[k]["I_mean"], hi[k]["I_sem"])]
    weaker = [1 for a, b in pairs
              if a["I_excess_mean"] - b["I_mean"] > 2 * math.hypot(a["I_excess_sem"], b["I_sem"])]
    return (f"Read as bounds (I − floor below the convection where the floor is too high, I above it), the "
            f"convection at ω {omegas[0]:g} exceeds even the upper bound at ω {omegas[-1]:g} by more than 2 "
            f"sem in {len(weaker)} of {len(pairs)} (Γ, D_c) slices. ")


def _floor_margin(p: dict) -> float | None:
    """What I − floor must exceed, either way, to mean anything: 2 sem, and the floor's own systematic error."""
    m, s, f = p.get("I_excess_mean"), p.get("I_excess_sem"), p.get("I_noise_floor_mean")
    if m is None or s is None:
        return None
    return max(2 * s, FLOOR_SYSTEMATIC * f if f is not None else 0.0)


def _above_floor(p: dict) -> bool:
    margin = _floor_margin(p)
    return margin is not None and p["I_excess_mean"] > margin


def _below_floor(p: dict) -> bool:
    margin = _floor_margin(p)
    return margin is not None and p["I_excess_mean"] < -margin


def _excess(p: dict) -> str:
    if p.get("I_excess_mean") is None:
        return "–"
    return (f"{pm(p['I_excess_mean'], p['I_excess_sem'], 0)} ({p['I_noise_floor_mean']:.0f})"
            + ("*" if _above_floor(p) else ""))


def _where(p: dict) -> str:
    return f"Γ {p['gamma']:g} ω {p['omega']:g} D_c {p['dc']:g}{'' if p['tube'] else ' (no tube)'}"


def _grid_flags(pts: list[dict]) -> str:
    parts = []
    bits = {name: bit for bit, name, _, _ in AGGREGATE_FLAGS}
    for name in ("drift", "memory", "failures", "few_replicas", "modified", "target_missed"):
        sel = [p for p in pts if (p["flags"] or 0) & bits[name]]
        if name == "target_missed":
            parts.append(f"target_missed {len(sel)} (the sem of Δz stayed above the target at the replica limit)")
        else:
            parts.append(f"{name} {len(sel)}" + (f" ({'; '.join(_where(p) for p in sel)})" if sel else ""))
    return ", ".join(parts)


def _duration(s) -> str:
    if s is None or not math.isfinite(s):
        return "–"
    return f"{s / 3600:.2f} h" if s >= 3600 else f"{s / 60:.1f} min"


def render(summary: dict, figure_names: list[str]) -> str:
    pts = summary["points"]
    tube = sorted((p for p in pts if p["tube"]), key=lambda p: (p["gamma"], p["omega"], -p["dc"]))
    control = {(p["gamma"], p["omega"], p["dc"]): p for p in pts if not p["tube"]}
    effect = {(p["gamma"], p["omega"], p["dc"]): p for p in tube_effect(pts)}
    verdicts = claims(summary)
    c, r = summary["counts"], summary["run"]
    ns = sum(p["nonstationary"] or 0 for p in pts)
    done = sum(p["done"] or 0 for p in pts)
    L = []
    L += ["# Results on the paper's grid", "",
          "<!-- Written by `python3 -m vibrobed.studies.paper_results ARCHIVE --docs docs` from the archive of "
          "campaigns/maeno1995.toml; do not edit by hand (the test paper_results_current compares it with "
          f"docs/figures/{NUMBERS}). -->", "",
          f"Archive `{summary['archive']}` of `campaigns/maeno1995.toml`, code {summary['git_commit'][:12]}, "
          f"created {summary['created']}.", "",
          "## What was run", "",
          f"- {len(pts)} grid points: " + " × ".join(f"{k} {_values(k, v)}" for k, v in summary["axes"].items())
          + ("; `tube.columns = false` is the bed without the tube, with Δz measured at the same place."
             if "tube.columns" in summary["axes"] else "; no no-tube controls."),
          f"- Each case: {r['grains.count']} grains, pre-shaken {r['init.preshake_periods']} periods at "
          f"Γ {r['init.preshake_gamma']}, ω {r['init.preshake_omega']}, then {r['run.periods']} periods of which "
          f"the first {r['run.transient_periods']} are discarded as transient (docs/STATISTICS.md).",
          f"- Replicas: {_replicas(summary['adaptive'])}. Cases: {c.get('done', 0)} done, {c.get('failed', 0)} "
          f"failed, {c.get('pending', 0)} pending.",
          f"- Cost: {_duration(summary['wall_s'])} of wall time on {summary['ranks']} ranks "
          f"({summary['ranks'] - 1} workers) of this 2-core machine, shared with other builds while it ran; "
          f"{_duration(summary['case_s_total'])} of case time in all, median {summary['case_s_median'] or 0:.1f} s "
          "per case.", "",
          "## Is the data stationary?", "",
          f"- {ns} of {done} done replicas carry a per-case stationarity flag (docs/STATISTICS.md §1): "
          + (", ".join(f"{name} {n}" for name, n in sorted(summary["case_flags"].items())) or "none")
          + f". By chance alone the per-case drift test (halves more than 3 sems apart, Δz and I) would flag "
          f"about {CASE_DRIFT_CHANCE * done:.1f}; late_transient and few_samples say the window is short for "
          "that replica's correlation time, not that it drifts." + _case_drift_reading(summary, done),
          "- Grid points, by flag (§2; a point can carry several): " + _grid_flags(pts)
          + f". By chance alone the halves test (Δz or I, p < {SIGNIFICANCE}) would flag about "
          f"{2 * SIGNIFICANCE * len(pts):.1f} of the {len(pts)} points, and the memory test about "
          f"{SIGNIFICANCE * len(pts):.1f}.",
          "- Points flagged for failures, drift or preparation memory are left out of the verdicts below.", "",
          "## The paper's claims", "",
          "Each claim is tested slice by slice with an inverse-variance weighted slope, and over all slices "
          f"by their combined slope; significant means p < {SIGNIFICANCE} (module docstring of "
          "`vibrobed.studies.paper_results`).", "",
          "| claim | verdict | combined slope ± se | p | slices for / against (of) | points left out |",
          "|---|---|---|---|---|---|"]
    for v in verdicts:
        n = sum(1 for s in v["slices"] if math.isfinite(s["slope"]))
        L.append(f"| {v['title']} | **{v['verdict']}** | {pm(v['combined'], v['combined_se'], 3)} | "
                 f"{pval(v['combined_p'])} | {v['agree']} / {v['oppose']} ({n}) | {v['excluded']} |")
    L += ["", "In words:", ""]
    L += [f"- {_in_words(v)}" for v in verdicts]
    L += ["", "## Every grid point", "",
          "Δz and I are means over replicas ± their standard error; each replica's Δz is itself a window "
          "mean. Flags: F failures > 10 %, D drift between halves, M preparation memory, T sem target missed, "
          "R fewer than 3 replicas, X physics overridden. `non-st.` counts replicas with a per-case "
          "stationarity flag.", "",
          "| Γ | ω | D_c | Δz tube | Δz no tube | tube effect | I tube | I − floor (floor) | I no tube | replicas | "
          "non-st. | memory slope (p) | flags |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in tube:
        key = (p["gamma"], p["omega"], p["dc"])
        ctl, eff = control.get(key), effect.get(key)
        flags = letters(p["flags"]) + ("/" + letters(ctl["flags"]) if ctl and ctl["flags"] else "")
        L.append(f"| {p['gamma']:g} | {p['omega']:g} | {p['dc']:g} | {pm(p['delta_z_mean'], p['delta_z_sem'])} | "
                 f"{pm(ctl['delta_z_mean'], ctl['delta_z_sem']) if ctl else '–'} | "
                 f"{pm(eff['delta_z_mean'], eff['delta_z_sem']) if eff else '–'} | "
                 f"{pm(p['I_mean'], p['I_sem'], 0)} | {_excess(p)} | "
                 f"{pm(ctl['I_mean'], ctl['I_sem'], 0) if ctl else '–'} | "
                 f"{p['done']}+{p['failed']}f | {p['nonstationary']} | "
                 f"{pm(p['memory_slope'], p['memory_slope_se'])} ({pval(p['memory_p'])}) | {flags or '–'} |")
    L += _follow_up(summary)
    L += ["", "## Figures", ""]
    L += [f"![{n}](figures/{n})" for n in figure_names]
    if summary["failures"]:
        L += ["", "## Failed replicas", ""]
        L += [f"- {f['grid']}, replica {f['replica']}: {f['reason']}" for f in summary["failures"]]
    L += ["", "## What this does not settle", "",
          "- I counts net crossings of cell faces and is biased upwards by diffusive back-and-forth crossings. "
          + ("This archive predates the noise-floor columns (schema 3, docs/STATISTICS.md §6), so I is not "
             "corrected here. " if not any(p.get("I_excess_mean") is not None for p in pts) else
             f"I − floor above subtracts the estimated floor (docs/STATISTICS.md §6). It counts as above the "
             f"floor (marked *) when it exceeds both 2 sem and the estimator's own systematic error, "
             f"{FLOOR_SYSTEMATIC:.0%} of the floor: so at {sum(1 for p in tube if _above_floor(p))} of the "
             f"{len(tube)} tube points, and below the floor by as much at {sum(1 for p in tube if _below_floor(p))}. "
             "Elsewhere convection cannot be told from noise at this precision. ")
          + (_bounds_reading(tube) if floor_biased(tube) else "")
          + "The floor extrapolates each face's structure function, a plateau for grains caged next to the face "
          "plus diffusion, from lags up to half the window to the whole window, with the shape shared by the "
          "faces of one depth. A face whose noise changes shape beyond half the window, or that differs from "
          "its depth group, is where the floor can be off; the systematic margin covers what the synthetic "
          "and resampled tests measured.",
          "- The model's springs are soft (docs/MODEL.md); whether these trends survive stiffer grains is a "
          "separate study.",
          "- The campaign is deterministic: rerunning it with the same code gives these numbers bit for bit; "
          "more replicas (`vibrobed extend`) shrink the error bars without changing the existing ones.", ""]
    return "\n".join(L)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.paper_results", description=__doc__.split("\n\n")[0])
    p.add_argument("archive", type=Path, nargs="?", help="an archive of campaigns/maeno1995.toml")
    p.add_argument("--follow-up", type=Path, help="an archive of the same campaign at some of "
                   "its points with a longer transient and window (--set run.periods=... --set "
                   "run.transient_periods=...): the points that drifted, shown beside the paper campaign")
    p.add_argument("--docs", type=Path, required=True, help="the docs directory (RESULTS.md, figures/)")
    p.add_argument("--check", action="store_true", help="exit 1 if RESULTS.md is not what the stored numbers give, "
                   "or the numbers predate the current physics")
    args = p.parse_args(argv)
    figures = args.docs / "figures"
    numbers = figures / NUMBERS
    if args.check:
        summary = json.loads(numbers.read_text())
        names = ["paper_delta_z.png", "paper_flow.png"]
        return check_current("RESULTS.md", args.docs / "RESULTS.md", render(summary, names), figures,
                             names, summary["physics_fingerprint"],
                             "run the paper campaign again")
    if args.archive is None:
        p.error("an archive is needed unless --check")
    summary = summarise(args.archive, figures / QUICK_NUMBERS)
    if args.follow_up is not None:
        follow = summarise(args.follow_up, figures / QUICK_NUMBERS)
        summary["follow_up"] = {k: follow[k] for k in ("archive", "run", "points", "wall_s", "counts")}
        summary["follow_up"]["same_seeds"] = same_seeds(args.archive, args.follow_up)
    figures.mkdir(parents=True, exist_ok=True)
    numbers.write_text(json.dumps(summary, indent=1, allow_nan=True) + "\n")
    names = draw(summary, figures)
    (args.docs / "RESULTS.md").write_text(render(summary, names))
    print(f"wrote {args.docs / 'RESULTS.md'}, {numbers} and {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
