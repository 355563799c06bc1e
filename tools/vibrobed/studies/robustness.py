"""docs/ROBUSTNESS.md from stiffness-study archives: which conclusions of the
soft 1995 model survive stiffer grains, whether I is above its noise floor,
where the soft model stops being granular, and what stiffness costs.

    mpirun -n 3 build/src/app/vibrobed sweep campaigns/stiffness_quick.toml --out sq.h5
    mpirun -n 3 build/src/app/vibrobed sweep campaigns/stiffness_quick_g7.toml --out sq7.h5
    python3 -m vibrobed.studies.robustness sq.h5 sq7.h5 --doc docs/ROBUSTNESS.md --figures docs/figures

Error bars are sem over replicas (docs/STATISTICS.md 2); the noise floor is
docs/STATISTICS.md 6; the stiffness mapping is docs/MODEL.md §2.1.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .. import archive as va
from . import robustness_figures as figs
from .verdicts import FLOOR_SYSTEMATIC, QUICK_NUMBERS, check_current, fingerprint, table
from .robustness_data import (CC_REST, CV_REST, PAPER_PERIODS, Group, best_throughput, load, paper_case_steps,
                              paper_grid_cost, points, scales, to_json, from_json, trends, verdict)

# A referee's thresholds for "granular" (docs/ROBUSTNESS.md §3), stated in the text.
MAX_OVERLAP_FRACTION = 0.10  # largest grain–grain (centre–centre) overlap / contact distance
MAX_FOLDED = 0.001           # mean fraction of grains folded
MAX_HELD = 1.0               # mean sub-particles held by the side backstops
# The paper campaign's replica range (campaigns/maeno1995.toml, adaptive).
PAPER_REPLICAS = (8, 16)
FULL_REPLICAS, FULL_WINDOW = 8, 60  # campaigns/stiffness.toml
NOMINAL_RATE = 50e6  # sub-particle steps/s of one unloaded worker (docs/PERFORMANCE.md)


def fmt(mean: float, sem: float, digits: int = 3) -> str:
    return va.format_mean_sem(mean, sem, None, digits=digits)


def num(v: float, digits: int = 3) -> str:
    return va.format_number(v, digits) if math.isfinite(v) else "–"


def point_label(g: Group) -> str:
    return f"Γ {g.gamma:g}, ω {g.omega:g}, Dc {g.dc:g}"


def above_noise(g: Group) -> bool:
    m, e, n = g.stat("excess")
    return (n >= 2 and math.isfinite(e) and m > 2 * e and g.pooled_noise_z() > 3
            and m > FLOOR_SYSTEMATIC * g.mean("I_noise_floor"))


def noise_reading(g: Group) -> str:
    """**yes** (above_noise), or inconclusive with the first test it misses."""
    if above_noise(g):
        return "**yes**"
    m, e, n = g.stat("excess")
    if n < 2 or not math.isfinite(e) or m <= 2 * e:
        return "inconclusive (2 sem)"
    if not g.pooled_noise_z() > 3:
        return "inconclusive (pooled z)"
    return f"inconclusive ({FLOOR_SYSTEMATIC:.0%})"


def what_was_run(runs: list[dict], groups: list[Group]) -> tuple[list[str], bool]:
    reduced = any(r["replicas"] < FULL_REPLICAS or r["window"] < FULL_WINDOW for r in runs)
    rows = [[f"`{os.path.basename(r['path'])}`", r["campaign"], r["cases"], f"{r['done']}/{r['failed']}",
             r["replicas"], num(r["periods"]), num(r["window"]), f"{r['wall_s'] / 60:.1f}"] for r in runs]
    out = ["## What was run", ""]
    out += table(["archive", "campaign", "cases", "done/failed", "replicas", "periods", "window", "worker min"], rows)
    s = ", ".join(f"{v:g}" for v in scales(groups))
    pts = "; ".join(f"Γ {p[0]:g}, ω {p[1]:g}, Dc {p[2]:g}" for p in points(groups))
    out += [f"Stiffness scales s ∈ {{{s}}} at {len(points(groups))} points of the paper grid ({pts}), the "
            "shipped paper scene (`campaigns/scenes/maeno1995.toml`) otherwise, with the campaigns' overrides:", ""]
    for r in runs:
        keys = ", ".join(f"`{k} = {v}`" for k, v in r["set"].items()) or "none"
        out.append(f"- `{r['campaign']}`: {keys}")
    if reduced:
        replicas = sorted({int(r["replicas"]) for r in runs})
        windows = sorted({int(r["window"]) for r in runs if math.isfinite(r["window"])})
        out += ["", f"**This is a reduced study.** The design is `campaigns/stiffness.toml` ({FULL_REPLICAS} "
                f"replicas, windows of at least {FULL_WINDOW} periods, at Γ {{5, 7}} × ω {{3, 5}} × Dc {{30, 18}}); "
                f"what ran here had {'/'.join(map(str, replicas))} replicas and "
                f"{'/'.join(map(str, windows))}-period windows. With few replicas an error bar is itself "
                "uncertain by tens of per cent: read every \"not significant\" below as *inconclusive*, not as "
                "*no effect*. `vibrobed extend` grows the archive to the design without changing these cases."]
    return out + [""], reduced


def noise_section(groups: list[Group]) -> list[str]:
    out = ["## 1. Is I above its noise floor?", "",
           "I = Σ over faces |net crossings| is positive without any flow; `I_noise_floor` is what I would be if "
           "no face had a persistent flow, from each face's structure function extrapolated to the window "
           "(docs/STATISTICS.md §6). *pooled z* = Σ(I − floor) / √Σ sd² over the replicas (sd: the spread of I "
           "about its floor without flow); *caged* is the share of the floor's variance that comes from "
           "bounded nets (grains rattling in a cage). A group is **above noise** when I − floor > 2 sem over "
           f"replicas, pooled z > 3, and I − floor exceeds the estimator's own systematic error, "
           f"{FLOOR_SYSTEMATIC:.0%} of the floor; otherwise it is *inconclusive*, with the first of the three "
           "tests it misses.", ""]
    rows = []
    for g in groups:
        if not g.n:
            continue
        rows.append([point_label(g), f"{g.s:g}", g.n, fmt(*g.stat("I")[:2]), num(g.mean("I_noise_floor"), 4),
                     fmt(*g.stat("excess")[:2]), fmt(*g.stat("ratio")[:2]), num(g.pooled_noise_z(), 3),
                     num(g.mean("I_noise_plateau"), 2), num(g.mean("I_noise_walk"), 3), noise_reading(g)])
    out += table(["point", "s", "n", "I ± sem", "floor", "I − floor ± sem", "I / floor", "pooled z", "caged",
                  "walk bound", "above noise"], rows)
    yes = [g for g in groups if g.n and above_noise(g)]
    ones = [g for g in groups if g.n and g.s == min(scales(groups))]
    out += [f"Above noise: {len(yes)} of {sum(1 for g in groups if g.n)} groups; at s = 1: "
            + (", ".join(point_label(g) for g in ones if above_noise(g)) or "none") + ". "
            "The walk bound (every gross crossing an independent step) lies far above I: the gross crossings "
            "are mostly grains rattling on a face within a period, which is why the floor is built from the "
            "nets between strobes instead.", ""]
    return out


def trends_section(groups: list[Group]) -> list[str]:
    out = ["## 2. Do the paper's trends survive stiffer grains?", "",
           "Each trend is a difference of two grid points at the same s, ± √(sem² + sem²); the verdict compares "
           "it with s = 1 (\"holds\": same sign and more than 2 errors from 0).", ""]
    cs = trends(groups)
    s0 = min(scales(groups)) if groups else 1.0
    ref = {c.name: c for c in cs if c.s == s0}
    rows = [[c.name, f"{c.s:g}", fmt(c.value, c.error), num(c.z, 2), verdict(ref.get(c.name), c)] for c in cs]
    out += table(["trend", "s", "value ± error", "z", "verdict"], rows)
    return out


def granular(g: Group) -> bool:
    return (g.max("overlap_cc") < MAX_OVERLAP_FRACTION * CC_REST and g.mean("folded_fraction") < MAX_FOLDED
            and g.mean("contained_mean") < MAX_HELD and g.n_failed == 0)


def limits_section(groups: list[Group]) -> list[str]:
    out = ["## 3. Where the soft model stops being granular", "",
           f"A referee's thresholds, stated here so that a user can pick s knowingly: the largest grain–grain "
           f"(centre–centre) overlap below {MAX_OVERLAP_FRACTION:.0%} of the contact distance ({CC_REST:g}; the "
           f"centre–wall overlap, of {CV_REST}, is shown too), fewer than "
           f"{MAX_FOLDED:.1%} of the grains folded (a ring diagonal shorter than Rc + Rr), the side backstops "
           f"(containment, a deviation from the paper) holding fewer than {MAX_HELD:g} sub-particle on average, "
           "and no failed replica. Overlaps are maxima over the replicas' whole runs (pre-shake included), the "
           "rest means over replicas.", ""]
    rows = []
    for g in groups:
        if not g.n and not g.n_failed:
            continue
        rows.append([point_label(g), f"{g.s:g}", f"{g.n}/{g.n_failed}", num(g.max("overlap_cv"), 3),
                     num(g.max("overlap_cc") / CC_REST, 2), num(g.max("max_spring_strain"), 2),
                     f"{100 * g.mean('folded_fraction'):.2f}", num(g.max("max_folded_grains"), 3),
                     num(g.mean("containment_per_period"), 4), num(g.mean("contained_mean"), 2),
                     num(g.max("max_grains_outside"), 2), "yes" if granular(g) else "**no**"])
    out += table(["point", "s", "done/failed", "max c–v overlap", "max c–c overlap / 6", "max spring strain",
                  "folded %", "max folded", "containment / period", "held (mean)", "max outside", "granular"],
                 rows)
    for p in points(groups):
        mine = [g for g in groups if (g.gamma, g.omega, g.dc) == p and g.n]
        ok = [g.s for g in mine if granular(g)]
        out.append(f"- Γ {p[0]:g}, ω {p[1]:g}, Dc {p[2]:g}: granular by these thresholds at s ∈ "
                   f"{{{', '.join(f'{v:g}' for v in ok)}}}" if ok else
                   f"- Γ {p[0]:g}, ω {p[1]:g}, Dc {p[2]:g}: not granular by these thresholds at any s run")
    return out + [""]


def cost_section(groups: list[Group]) -> list[str]:
    out = ["## 4. What stiffness costs", "",
           "A case at s takes √s times the steps of s = 1 (docs/MODEL.md §2.1); the cost per step does not "
           "depend on s (the throughput below is flat within the machine's load). The machine was shared (a "
           "running paper campaign, other builds; the workers' share varied several-fold), so wall times of "
           "this study's cases are not a measure; the table uses the steps, which are exact, and the best "
           "window throughput measured at each s. The paper grid is `campaigns/maeno1995.toml`: 27 points × "
           f"tube / no tube, the shipped preparation, {PAPER_PERIODS} periods, 8–16 adaptive replicas, 1000 "
           "sub-particles.", ""]
    rows = []
    for s in scales(groups):
        rate = best_throughput(groups, s)
        case = paper_case_steps(s) * 1000 / rate
        lo, hi = (paper_grid_cost(groups, s, r) / 3600 for r in PAPER_REPLICAS)
        wall = [g.mean("wall_s") for g in groups if g.s == s and g.n]
        nominal = (lo * rate / NOMINAL_RATE, hi * rate / NOMINAL_RATE)
        rows.append([f"{s:g}", round(2 * math.pi / 3 / (1e-3 / math.sqrt(s))), f"{paper_case_steps(s):,}",
                     f"{rate / 1e6:.1f} M/s", f"{case:.0f} s", f"{lo:.1f}–{hi:.1f}",
                     f"{nominal[0]:.1f}–{nominal[1]:.1f}",
                     f"{sum(wall) / len(wall):.0f}" if wall else "–"])
    out += table(["s", "steps / period (ω 3)", "steps of a paper case (ω 3)", "best throughput",
                  "paper case (ω 3)", "paper grid, core-hours",
                  "at 50 M/s", "wall s / case here (loaded)"], rows)
    return out


FIGURES = ("robustness_observables.png", "robustness_limits.png", "robustness_cost.png")
NUMBERS = "robustness.json"


def render(groups: list[Group], runs: list[dict], rel: str, notes: str) -> str:
    """The page from the study's numbers alone (docs/figures/robustness.json) and the hand-written notes."""
    lines = ["# Robustness: stiffness, the noise floor of I, and the model's limits", "",
             "<!-- Written by `python3 -m vibrobed.studies.robustness` (tools/vibrobed/studies/robustness.py) from "
             f"the archives named below, through docs/figures/{NUMBERS}; the test robustness_current compares "
             "the two. Rerun it rather than editing the numbers. -->", "",
             "The paper's grains are very soft (k/m = 600 for grains 6 across): centre discs sink deep into wall "
             "discs, a few grains fold, and grains would leave through the side walls without the containment "
             "backstops. `contact.stiffness_scale` = s multiplies every stiffness by s and every dashpot by √s "
             "(same restitution, contact time / √s) and divides the step by √s (docs/MODEL.md §2.1). This page "
             "asks which conclusions survive as s grows, whether the convection strength I is above its own "
             "noise, where the soft model stops being granular, and what stiffness costs.", ""]
    run_lines, _ = what_was_run(runs, groups)
    lines += run_lines
    lines += noise_section(groups)
    lines += [f"![observables]({rel}/{FIGURES[0]})", ""]
    lines += trends_section(groups)
    lines += limits_section(groups)
    lines += [f"![limits]({rel}/{FIGURES[1]})", ""]
    lines += cost_section(groups)
    lines += [f"![cost]({rel}/{FIGURES[2]})", ""]
    if notes:
        lines += [notes.rstrip(), ""]
    return "\n".join(lines)


def _notes(doc: Path) -> str:
    notes = doc.parent / "robustness_notes.md"
    return notes.read_text() if notes.exists() else ""


def write(paths: list[str], doc: Path, fig_dir: Path) -> None:
    groups, runs = load(paths)
    runs = [dict(r, path=os.path.basename(r["path"])) for r in runs]
    fig_dir.mkdir(parents=True, exist_ok=True)
    data = to_json(groups, runs)
    data["physics_fingerprint"] = fingerprint(fig_dir / QUICK_NUMBERS)
    (fig_dir / NUMBERS).write_text(json.dumps(data, indent=None, allow_nan=False) + "\n")
    pictures = [figs.observables(groups, fig_dir), figs.limits(groups, fig_dir), figs.cost(groups, fig_dir)]
    assert tuple(p.name for p in pictures) == FIGURES
    doc.write_text(render(groups, runs, os.path.relpath(fig_dir, doc.parent), _notes(doc)))


def check(doc: Path, fig_dir: Path) -> int:
    """0 when the page is what its stored numbers give and they were measured with today's physics."""
    numbers = fig_dir / NUMBERS
    if not numbers.exists():
        print(f"robustness page is stale: {numbers} is missing", file=sys.stderr)
        return 1
    data = json.loads(numbers.read_text())
    groups, runs = from_json(data)
    return check_current("ROBUSTNESS.md", doc, render(groups, runs, os.path.relpath(fig_dir, doc.parent), _notes(doc)),
                         fig_dir, FIGURES, data.get("physics_fingerprint", ""), "run the stiffness campaign again")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.robustness", description=__doc__.split("\n\n")[0])
    p.add_argument("archives", nargs="*", help="archives of campaigns/stiffness*.toml")
    p.add_argument("--doc", type=Path, default=Path("docs/ROBUSTNESS.md"), help="the page to write")
    p.add_argument("--figures", type=Path, default=Path("docs/figures"), help="the figure directory")
    p.add_argument("--check", action="store_true", help="exit 1 if the page is not what the stored numbers give, "
                   "or the numbers predate the current physics")
    args = p.parse_args(argv)
    if args.check:
        return check(args.doc, args.figures)
    if not args.archives:
        p.error("archives are needed unless --check")
    try:
        write(args.archives, args.doc, args.figures)
    except va.ArchiveError as e:
        print(f"robustness: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.doc}, {args.figures / NUMBERS} and its figures in {args.figures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
