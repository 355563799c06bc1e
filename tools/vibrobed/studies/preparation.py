"""A cheaper preparation, tested: docs/PREPARATION.md from an archive of campaigns/preparation.toml.

The campaign runs the same grid points with the settling stages at the run's dt
(`init.settle_dt_factor` 1) and at a multiple of it, with and without the
pre-shake. Each grid point at factor f is compared with its twin at factor 1
(every other axis equal): the window's Δz and I, the initial Δz (the state at
t = 0, which is what the settling makes), and the stationarity checks of
docs/STATISTICS.md (halves, memory, per-case drift). The protocols are called
equivalent when no difference is found: neither a common shift over the pairs
(inverse-variance combination) nor pair-by-pair differences beyond chance
(Σ z² against χ² with one degree of freedom per pair), each at p < 0.01, and
the same flags as at factor 1.

    python3 -m vibrobed.studies.preparation ARCHIVE --long LONG --row ROW [--row ROW] --docs docs   # write
    python3 -m vibrobed.studies.preparation --docs docs --check                                     # 0 when current
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from .. import archive as va
from ..stats import mean_sem
from . import preparation_long
from .verdicts import (QUICK_NUMBERS, SIGNIFICANCE, check_current, code_label, combine, fingerprint, letters, pm,
                       pval, table)

FACTOR_KEY = "init.settle_dt_factor"
PRESHAKE_KEY = preparation_long.PRESHAKE_KEY
DRIFT_FLAG = 2  # aggregates/flags bit 1 (docs/STATISTICS.md §2)
NUMBERS = "preparation.json"
PAGE = "PREPARATION.md"
# (label, per-case column, decimals)
QUANTITIES = (("Δz", "delta_z_mean", 2), ("I", "I", 0), ("initial Δz", "initial_delta_z", 2))


def chi2_sf(x: float, k: int) -> float:
    """P(χ²_k ≥ x): the regularised upper incomplete gamma Q(k/2, x/2), by its
    series (x small) or its continued fraction (Numerical Recipes' gammq)."""
    if k <= 0 or not math.isfinite(x):
        return math.nan
    if x <= 0:
        return 1.0
    a, y = 0.5 * k, 0.5 * x
    log_front = -y + a * math.log(y) - math.lgamma(a)
    if y < a + 1:
        term = total = 1.0 / a
        n = a
        for _ in range(1000):
            n += 1
            term *= y / n
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return max(0.0, 1.0 - total * math.exp(log_front))
    b = y + 1 - a
    c, d = 1e300, 1.0 / b
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1.0 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return math.exp(log_front) * h


def _group(a: va.Archive, g: int, agg: dict) -> dict:
    cases = a.cases_of(g)
    out = {"n": int(cases.size), "failed": int(agg["failed"][g]), "flags": int(agg["flags"][g]),
           "delta_z_halves_p": float(agg["delta_z_halves_p"][g]), "I_halves_p": float(agg["I_halves_p"][g]),
           "memory": [float(agg["memory_slope"][g]), float(agg["memory_slope_se"][g])],
           "memory_p": float(agg["memory_p"][g])}
    for column in [c for _, c, _ in QUANTITIES] + ["delta_z_halves_diff"]:
        mean, sem, _ = mean_sem(np.asarray(a.case(column), dtype=float)[cases])
        out[column] = [mean, sem]
    flags = np.nan_to_num(np.asarray(a.case("stationarity_flags"), dtype=float)[cases]).astype(int)
    out["drifting_cases"] = int(np.count_nonzero(flags))
    for column in ("settle_steps", "steps", "wall_s"):
        v = np.asarray(a.case(column), dtype=float)[cases]
        out[column] = float(np.median(v)) if v.size else math.nan
    return out


def _twins(a: va.Archive, agg: dict, key: str, base) -> list[dict]:
    """Every grid point whose axis `key` is not `base`, with its twin at `base` (every other axis equal)."""
    keys = list(a.axes)
    if key not in keys:
        return []
    drive = a.grid_drive()  # Γ, ω, D_c of every point, axes or not
    points = {tuple(a.grid_values(g)[k] for k in keys): g for g in range(a.grid_points)}
    k = keys.index(key)
    out = []
    for values, g in points.items():
        twin = points.get(values[:k] + (base,) + values[k + 1:])
        if values[k] == base or twin is None:
            continue
        at = {name: v for name, v in zip(keys, values) if name != key}
        at.update({"drive.gamma": float(drive["gamma"][g]), "drive.omega": float(drive["omega"][g]),
                   "tube.dc": float(drive["dc"][g])})
        out.append({"at": at, "value": values[k], "base": _group(a, twin, agg), "other": _group(a, g, agg)})
    out.sort(key=lambda p: (p["value"], *(str(v) for v in p["at"].values())))
    return out


def numbers(path: str) -> dict:
    """The study's numbers from one archive: every grid point at a settling factor other than 1 with
    its twin at 1, and (when the pre-shake is an axis) every pre-shaken point with its twin without."""
    with va.open_archive(path) as a:
        if FACTOR_KEY not in a.axes:
            raise va.ArchiveError(f"{path}: no axis {FACTOR_KEY}: not an archive of campaigns/preparation.toml")
        agg = a.aggregates()
        pairs = _twins(a, agg, FACTOR_KEY, 1.0)
        preshake = _twins(a, agg, PRESHAKE_KEY, 0.0)
        counts = a.counts
        runs = a.runs()
        provenance = a.provenance()
        campaign = a.campaign_name
    return {"archive": os.path.basename(path), "commit": code_label(provenance), "campaign": campaign,
            "cases": sum(counts.values()), "done": counts.get("done", 0), "failed": counts.get("failed", 0),
            "campaign_wall_s": sum(r["end_time"] - r["start_time"] for r in runs
                                   if math.isfinite(r.get("end_time", math.nan))),
            "pairs": pairs, "preshake_pairs": preshake}


def comparison(pairs: list[dict], column: str, relative: bool = False) -> dict:
    """`other` minus `base` over the pairs ([mean, sem] under `column`; with `relative`, other / base − 1):
    per pair (estimate, se, z), their inverse-variance combination and Σ z² against χ²."""
    rows = []
    for p in pairs:
        (m1, s1), (m2, s2) = p["base"][column], p["other"][column]
        if relative:
            est = m2 / m1 - 1.0
            se = (m2 / m1) * math.hypot(s1 / m1, s2 / m2)
        else:
            est, se = m2 - m1, math.hypot(s1, s2)
        se = se if math.isfinite(se) else math.nan
        rows.append({"estimate": est, "se": se, "z": est / se if se > 0 else math.nan})
    usable = [r for r in rows if math.isfinite(r["z"])]
    shift, shift_se, shift_p = combine(usable)
    chi2 = float(sum(r["z"] ** 2 for r in usable))
    chi2_p = chi2_sf(chi2, len(usable))
    same = (math.isfinite(shift_p) and shift_p >= SIGNIFICANCE and math.isfinite(chi2_p) and chi2_p >= SIGNIFICANCE)
    return {"rows": rows, "shift": shift, "shift_se": shift_se, "shift_p": shift_p, "chi2": chi2,
            "dof": len(usable), "chi2_p": chi2_p, "max_abs_z": max((abs(r["z"]) for r in usable), default=math.nan),
            "same": same}


def _at(p: dict, *skip: str) -> str:
    at = p["at"]
    parts = [f"Γ {at['drive.gamma']:g}", f"ω {at['drive.omega']:g}"]
    if math.isfinite(at["tube.dc"]):
        parts.append(f"D_c {at['tube.dc']:g}")
    if PRESHAKE_KEY in at and PRESHAKE_KEY not in skip:
        parts.append(f"pre-shake {at[PRESHAKE_KEY]:g}")
    if FACTOR_KEY in at and FACTOR_KEY not in skip:
        parts.append(f"settle factor {at[FACTOR_KEY]:g}")
    return ", ".join(parts)


def _summary_row(label: str, c: dict, digits: int, percent: bool = False) -> list[str]:
    scale, unit = (100.0, " %") if percent else (1.0, "")
    lo, hi = c["shift"] - 2 * c["shift_se"], c["shift"] + 2 * c["shift_se"]
    return [label, pm(scale * c["shift"], scale * c["shift_se"], digits) + unit,
            f"{scale * lo:.{digits}f} … {scale * hi:.{digits}f}{unit}", pval(c["shift_p"]),
            f"{c['chi2']:.1f} / {c['dof']}", pval(c["chi2_p"]), f"{c['max_abs_z']:.1f}",
            "**same**" if c["same"] else "**differs**"]


SUMMARY_HEADER = ["quantity", "common shift", "± 2 se", "p", "Σ z² / pairs", "p (χ²)", "largest |z|", "reading"]


def _same_bed(pairs: list[dict]) -> tuple[list[str], bool, dict]:
    lines = ["## 1. The same bed?", "",
             "Larger step minus run's step, per pair (z = difference / combined sem). The table after it "
             "combines the pairs: a common shift (inverse-variance mean, with ± 2 se and the p of shift = 0) "
             "and Σ z² against χ² with one degree of freedom per pair (differences that vary from pair to "
             f"pair). **Same** means neither is below p = {SIGNIFICANCE:g}.", ""]
    comps = {column: comparison(pairs, column) for _, column, _ in QUANTITIES}
    rows = []
    for k, p in enumerate(pairs):
        row = [_at(p, FACTOR_KEY), f"{p['value']:g}", f"{p['base']['n']} ({p['base']['failed']})",
               f"{p['other']['n']} ({p['other']['failed']})"]
        for _, column, digits in QUANTITIES:
            r = comps[column]["rows"][k]
            row.append(f"{pm(*p['base'][column], digits)} → {pm(*p['other'][column], digits)} (z {r['z']:+.1f})"
                       if math.isfinite(r["z"]) else "–")
        rows.append(row)
    lines += table(["point", "factor", "done (failed), 1", "done (failed), f"] +
                    [f"{label}: factor 1 → f" for label, _, _ in QUANTITIES], rows)
    relative_i = comparison(pairs, "I", relative=True)
    memory = comparison(pairs, "memory")
    lines += table(SUMMARY_HEADER, [_summary_row(label, comps[column], digits) for label, column, digits in QUANTITIES] +
                   [_summary_row("I, relative", relative_i, 1, percent=True), _summary_row("memory slope", memory, 2)])
    same = all(c["same"] for c in comps.values()) and relative_i["same"] and memory["same"]
    return lines, same, {"I_relative": relative_i, "delta_z": comps["delta_z_mean"]}


def _same_checks(pairs: list[dict]) -> tuple[list[str], int]:
    lines = ["## 2. The same checks?", "",
             "The stationarity checks of docs/STATISTICS.md at each grid point (halves p for Δz and I, the "
             "memory slope of the window Δz on the initial Δz, the flags) and the count of cases with a "
             "per-case drift flag.", ""]
    rows = []
    for p in pairs:
        cells = [_at(p, FACTOR_KEY), f"{p['value']:g}"]
        for side in ("base", "other"):
            g = p[side]
            cells.append(f"{pval(g['delta_z_halves_p'])} / {pval(g['I_halves_p'])}")
            cells.append(f"{pm(*g['memory'])} ({pval(g['memory_p'])})")
            cells.append((letters(g["flags"]) or "–") + f", {g['drifting_cases']}")
        rows.append(cells)
    lines += table(["point", "factor", "halves p Δz / I (1)", "memory slope (1)", "flags, drifting cases (1)",
                    "halves p Δz / I (f)", "memory slope (f)", "flags, drifting cases (f)"], rows)
    differ = sum(1 for p in pairs if p["base"]["flags"] != p["other"]["flags"])
    drift = [sum(p[side]["drifting_cases"] for p in pairs) for side in ("base", "other")]
    lines += [f"Grid-point flags differ at {differ} of {len(pairs)} pairs; {drift[0]} cases drift at factor 1 "
                  f"and {drift[1]} at the larger step.", ""]
    return lines, differ


def _cost(pairs: list[dict]) -> list[str]:
    lines = ["## 3. What it saves", "",
             "Median steps of a case (exact) and median wall time of a case (this machine, as loaded during the "
             "campaign).", ""]
    rows = []
    for p in pairs:
        base, other = p["base"], p["other"]
        all_base, all_other = base["steps"] + base["settle_steps"], other["steps"] + other["settle_steps"]
        rows.append([_at(p, FACTOR_KEY), f"{p['value']:g}",
                     f"{base['settle_steps']:,.0f} → {other['settle_steps']:,.0f}",
                     f"{all_base:,.0f} → {all_other:,.0f}", f"{all_other / all_base:.2f}",
                     f"{base['wall_s']:.1f} → {other['wall_s']:.1f}", f"{other['wall_s'] / base['wall_s']:.2f}"])
    return lines + table(["point", "factor", "preparation steps", "all steps", "ratio", "wall s", "ratio"], rows)


def _preshake(pairs: list[dict]) -> tuple[list[str], list[str]]:
    """The pre-shake against none, and the points where the two preparations disagree in both sets."""
    if not pairs:
        return [], []
    lines = ["## 4. What the pre-shake changes", "",
             "The same archive answers a second question: the shipped preparation (the 20-period pre-shake, "
             "docs/STATISTICS.md §4) against the paper's (none), at each settling factor, i.e. in two "
             "independent sets of replicas. The halves difference is the second half of the window minus the "
             "first (mean over the replicas): its sign says which way a bed still moves.", ""]
    comp = comparison(pairs, "delta_z_mean")
    rows = []
    for k, p in enumerate(pairs):
        base, other = p["base"], p["other"]
        rows.append([_at(p, PRESHAKE_KEY), f"{p['value']:g}",
                     f"{pm(*base['delta_z_mean'])} → {pm(*other['delta_z_mean'])} (z {comp['rows'][k]['z']:+.1f})",
                     f"{pm(*base['delta_z_halves_diff'])} ({pval(base['delta_z_halves_p'])})",
                     f"{pm(*other['delta_z_halves_diff'])} ({pval(other['delta_z_halves_p'])})",
                     f"{pm(*base['memory'])} → {pm(*other['memory'])}",
                     f"{letters(base['flags']) or '–'} → {letters(other['flags']) or '–'}"])
    lines += table(["point", "pre-shake", "Δz: none → pre-shake", "halves difference (p), none",
                    "halves difference (p), pre-shake", "memory slope", "flags"], rows)
    by_point: dict[str, list[float]] = {}
    for k, p in enumerate(pairs):
        by_point.setdefault(_at(p, PRESHAKE_KEY, FACTOR_KEY), []).append(comp["rows"][k]["z"])
    apart = [name for name, zs in by_point.items() if len(zs) > 1 and all(abs(z) >= 3 for z in zs)]
    drifting = sorted({_at(p, PRESHAKE_KEY, FACTOR_KEY) + (", pre-shake" if side == "other" else ", no pre-shake")
                       for p in pairs for side in ("base", "other") if p[side]["flags"] & DRIFT_FLAG})
    reading = []
    if apart:
        reading.append(f"The two preparations give different Δz, by 3 combined sems or more in both sets of "
                       f"replicas, at: {'; '.join(apart)}. Neither preparation reaches the other's state within "
                       "the window there, so Δz at those points depends on the preparation; the shipped one is a "
                       "choice (docs/STATISTICS.md §4), not a proof.")
    if drifting:
        reading.append(f"The halves test flags drift (D) at: {'; '.join(drifting)}: the window there is not yet "
                       "stationary, whatever the settling step.")
    return lines, reading


def render(data: dict, rel: str = "figures") -> str:
    pairs = data["pairs"]
    fs = ", ".join(f"{f:g}" for f in sorted({p["value"] for p in pairs}))
    lines = ["# Preparation: a cheaper settling, the pre-shake, and the window at ω 5", "",
             "<!-- Written by `python3 -m vibrobed.studies.preparation` (tools/vibrobed/studies/preparation.py) "
             f"from the archive named below, through docs/figures/{NUMBERS}; the test "
             "test_shipped_preparation_page_is_current (tests/tools) compares the two. Rerun it rather than "
             "editing the numbers. -->", "",
             "The preparation of docs/MODEL.md §6 settles the bed with the vessel at rest, with drag "
             "(`init.drag_time`) and then without (`init.free_settle_time`), at the run's step: in the paper "
             "scene 60,000 steps, as many as 29 periods at ω 3. Nothing is measured there, so "
             f"`init.settle_dt_factor` lets those stages step a multiple of dt (here {fs}; the pre-shake and the "
             "run keep the run's dt). This page asks whether the bed so prepared is the same bed: each grid point "
             "at the larger step is compared with its twin at the run's step (every other axis equal, "
             "independent seeds), §1–3. The same archive compares the shipped pre-shake with none (§4); longer "
             "runs ask whether the two preparations meet (§5) and whether the shipped window reaches the late "
             "state along the ω 5 row (§6), when their archives are given.", "",
             "## What was run", "",
             f"`{data['archive']}` (code {data['commit']}), campaign `{data['campaign']}`: {data['cases']} cases, "
             f"{data['done']} done, {data['failed']} failed, {data['campaign_wall_s'] / 60:.1f} min of campaign "
             "wall time on 2 workers. Error bars are sem over the replicas (docs/STATISTICS.md §2).", ""]
    bed, same, comps = _same_bed(pairs)
    checks, differ = _same_checks(pairs)
    shake, shake_reading = _preshake(data.get("preshake_pairs", []))
    long = preparation_long.section(data["long"], rel) if data.get("long") else []
    long += preparation_long.row_section(data["row"]) if data.get("row") else []
    lines += bed + checks + _cost(pairs) + shake + long + ["## Reading", ""]
    if same and differ == 0:
        i, dz = comps["I_relative"], comps["delta_z"]
        lines += ["**The settling step.** No difference is found between the bed settled at the larger step and "
                  "at the run's step: not in the window's Δz and I, not in the initial Δz, not in the memory "
                  "slope, not in the flags. Within ± 2 se, a common shift of Δz lies in "
                  f"{dz['shift'] - 2 * dz['shift_se']:.2f} … {dz['shift'] + 2 * dz['shift_se']:.2f} and one of I in "
                  f"{100 * (i['shift'] - 2 * i['shift_se']):.1f} … {100 * (i['shift'] + 2 * i['shift_se']):.1f} %. "
                  "`init.settle_dt_factor` stays 1 by default, so that every archive and hash so far stays "
                  "reproducible; a campaign or scene may set it to save the preparation steps of §3.", ""]
    else:
        lines += ["**The settling step.** A difference is found (a row marked **differs** in §1, or the flags "
                  "in §2): the larger settling step does not prepare the same bed at these points, and "
                  "`init.settle_dt_factor` is to be left at 1 for results.", ""]
    if shake_reading:
        lines += ["**The pre-shake.** " + " ".join(shake_reading), ""]
    return "\n".join(lines)


def write(path: str, docs: Path, long_path: str | None = None, row_paths: list[str] | None = None) -> None:
    data = numbers(path)
    figures = docs / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    if long_path:
        data["long"] = preparation_long.numbers(long_path)
        preparation_long.figure(data["long"], figures)
    if row_paths:
        data["row"] = preparation_long.row_numbers(row_paths)
    data["physics_fingerprint"] = fingerprint(figures / QUICK_NUMBERS)
    (figures / NUMBERS).write_text(json.dumps(data, indent=1, allow_nan=True) + "\n")
    (docs / PAGE).write_text(render(data))


def check(docs: Path) -> int:
    numbers_file = docs / "figures" / NUMBERS
    if not numbers_file.exists():
        print(f"{PAGE} is stale: {numbers_file} is missing", file=sys.stderr)
        return 1
    data = json.loads(numbers_file.read_text())
    names = (preparation_long.FIGURE,) if data.get("long") else ()
    return check_current(PAGE, docs / PAGE, render(data), docs / "figures", names,
                         data.get("physics_fingerprint", ""), "run campaigns/preparation*.toml again")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.preparation", description=__doc__.split("\n\n")[0])
    p.add_argument("archive", nargs="?", help="archive of campaigns/preparation.toml")
    p.add_argument("--long", help="archive of campaigns/preparation_long.toml (section 5)")
    p.add_argument("--row", action="append", help="archive of campaigns/window_omega*.toml (section 6; "
                   "repeat for several)")
    p.add_argument("--docs", type=Path, default=Path("docs"), help="the docs directory (page and figures/)")
    p.add_argument("--check", action="store_true", help="exit 1 if the page is not what the stored numbers give, "
                   "or the numbers predate the current physics")
    args = p.parse_args(argv)
    if args.check:
        return check(args.docs)
    if not args.archive:
        p.error("an archive is needed unless --check")
    try:
        write(args.archive, args.docs, args.long, args.row)
    except va.ArchiveError as e:
        print(f"preparation: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.docs / PAGE} and {args.docs / 'figures' / NUMBERS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
