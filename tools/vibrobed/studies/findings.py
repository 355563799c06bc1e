"""The paper's closing conjecture, tested: docs/FINDINGS.md and its figures, from an archive.

Maeno (1995, §V) conjectures that convection pushes the material inside the
tube up, that friction with the tube keeps it from fluidising so that it
stays denser, and that the denser material is pushed down: a thinner, more
frictional tube has a lower level inside. campaigns/conjecture.toml runs the
bed with a rough tube (disc columns, the paper's) and a smooth one (flat
columns: their faces carry no vertical force) across D_c and ω. This module
reduces its archive to one JSON file (docs/figures/findings.json), then writes
docs/FINDINGS.md and the figures from those numbers alone:

    python3 -m vibrobed.studies.findings ARCHIVE --docs docs      # summarise, draw, write
    python3 -m vibrobed.studies.findings --docs docs --check      # FINDINGS.md matches the JSON?
    python3 -m vibrobed.studies.findings ARCHIVE --out DIR/X.md   # anywhere else (figures in DIR/figures)

Per grid point the bed quantities (docs/MEASUREMENTS.md) are means over done
replicas with their sem; inside − outside is the paired difference within
each replica. Each link of the conjecture is a claim over the grid points,
tested point by point and combined (vibrobed.studies.verdicts, p < 0.01);
points flagged for failures, drift or preparation memory are left out.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from vibrobed.archive import open_archive, student_two_sided_p
from vibrobed.studies.verdicts import (EXCLUDING_FLAGS, QUICK_NUMBERS, SIGNIFICANCE, check_current, fingerprint,
                                       trend, verdict, z_p)

NUMBERS = "findings.json"
QUANTITIES = ("packing_fraction", "granular_temperature", "pressure")
CASE_KEYS = tuple(f"{q}_{r}" for q in QUANTITIES for r in ("inside", "outside")) + (
    "tube_force_z_inner", "tube_force_z_outer", "tube_force_z_end", "tube_force_n_inner", "mouth_flux_up", "I")
PHASE_KEYS = ("mouth_flux_up_phase", "tube_force_z_inner_phase")
WALL_WORDS = {"discs": "rough", "flat": "smooth"}
RUN_KEYS = ("init.preshake_periods", "run.periods", "run.transient_periods", "measure.phases", "grains.count",
            "drive.gamma", "tube.walls")


def _finite(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _stat(values) -> dict:
    """Mean, sem over replicas, n and the two-sided p of mean = 0 (Student, n − 1)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = len(v)
    mean = float(np.mean(v)) if n else math.nan
    sem = float(np.std(v, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    p = student_two_sided_p(mean / sem, n - 1) if n > 1 and sem > 0 else math.nan
    return {"mean": _finite(mean), "sem": _finite(sem), "n": n, "p": _finite(p)}


# -- archive -> numbers ------------------------------------------------------
def summarise(archive: Path, quick_numbers: Path) -> dict:
    with open_archive(str(archive)) as a:
        prov = a.provenance()
        grid = a.grid_frame()
        default_walls = str(a.scene_value("tube.walls", "discs"))
        cases = {k: np.asarray(a.case(k), dtype=float) for k in CASE_KEYS + PHASE_KEYS}
        phases = int(a.scene_value("measure.phases", 4))
        points = []
        for g, row in grid.iterrows():
            sel = a.cases_of(g)
            walls = str(a.grid_values(g).get("tube.walls", default_walls))
            p = {"dc": float(row["tube.dc"]), "omega": float(row["drive.omega"]), "gamma": float(row["drive.gamma"]),
                 "walls": WALL_WORDS.get(walls, walls),
                 "delta_z_mean": _finite(row["delta_z_mean"]), "delta_z_sem": _finite(row["delta_z_sem"]),
                 "done": int(row["done"]), "failed": int(row["failed"]), "nonstationary": int(row["nonstationary"]),
                 "flags": int(row["flags"])}
            for k in CASE_KEYS:
                p[k] = _stat(cases[k][sel])
            for q in QUANTITIES:
                p[f"{q}_difference"] = _stat(cases[f"{q}_inside"][sel] - cases[f"{q}_outside"][sel])
            for k in PHASE_KEYS:
                p[k] = [_stat(cases[k][sel, j]) for j in range(phases)]
            points.append(p)
        run = {k: a.scene_value(k) for k in RUN_KEYS}
        case_s = float(np.nansum(a.case("wall_s")[a.done]))
        runs = a.runs()
        wall = sum(max(0.0, r["end_time"] - r["start_time"]) for r in runs if r["end_time"] > 0)
        workers = max((r["ranks"] for r in runs), default=1) - 1
        counts = dict(a.counts)
    return {"archive": archive.name, "git_commit": prov.get("git_commit", ""), "run": run, "counts": counts,
            "case_s_total": case_s, "wall_s": wall, "workers": max(1, workers), "phases": phases,
            "physics_fingerprint": fingerprint(quick_numbers), "points": points}


# -- claims ------------------------------------------------------------------
def _trusted(*points) -> bool:
    return not any((p["flags"] or 0) & EXCLUDING_FLAGS for p in points)


def _entry(at: str, mean, sem, p=None) -> dict:
    ok = mean is not None and sem is not None and sem > 0
    return {"at": at, "estimate": mean if ok else math.nan, "se": sem if ok else math.nan,
            "p": (p if p is not None else z_p(mean, sem)) if ok else math.nan}


def _where(p: dict) -> str:
    return f"D_c {p['dc']:g}, ω {p['omega']:g}"


def _pairs(points: list[dict]) -> list[tuple[dict, dict]]:
    """(rough, smooth) at the same D_c, ω and Γ."""
    smooth = {(p["dc"], p["omega"], p["gamma"]): p for p in points if p["walls"] == "smooth"}
    return [(p, smooth[k]) for p in points if p["walls"] == "rough"
            and (k := (p["dc"], p["omega"], p["gamma"])) in smooth]


def _claim(key: str, title: str, entries: list[dict], sign: int, excluded: int, meaning: str) -> dict:
    return {"id": key, "title": title, "meaning": meaning, "entries": entries, "excluded": excluded,
            **verdict(entries, sign)}


# The links the one-sentence conclusion reads, by id (titles are prose and may be reworded).
FRICTION_DENSER, LEVEL_WITHOUT_FRICTION, THINNER_LOWER = "friction_denser", "level_without_friction", "thinner_lower"


def claims(summary: dict) -> list[dict]:
    pts = summary["points"]
    rough = [p for p in pts if p["walls"] == "rough"]
    out = []
    ok = [p for p in rough if _trusted(p)]
    for q, sign, words in (("packing_fraction", +1, "denser"), ("granular_temperature", -1, "cooler (less fluidised)")):
        out.append(_claim(f"inside_{q}", f"Inside the rough tube the bed is {words} than outside", [
            _entry(_where(p), p[f"{q}_difference"]["mean"], p[f"{q}_difference"]["sem"], p[f"{q}_difference"]["p"])
            for p in ok], sign, len(rough) - len(ok), f"{q.replace('_', ' ')} inside − outside, paired per replica"))
    pairs = _pairs(pts)
    good = [(r, s) for r, s in pairs if _trusted(r, s)]

    def difference(key):
        return [_entry(_where(r), *_diff(r, s, key)) for r, s in good]

    out.append(_claim(FRICTION_DENSER, "Friction makes the inside denser: rough tube denser inside than smooth",
                      difference("packing_fraction_inside"), +1, len(pairs) - len(good),
                      "packing fraction inside, rough − smooth"))
    out.append(_claim("friction_cooler",
                      "Friction keeps the inside from fluidising: rough tube cooler inside than smooth",
                      difference("granular_temperature_inside"), -1, len(pairs) - len(good),
                      "granular temperature inside, rough − smooth"))
    out.append(_claim(LEVEL_WITHOUT_FRICTION, "Without friction the level inside is higher: Δz smooth − rough > 0",
                      [_entry(_where(r), *_diff(s, r, "delta_z")) for r, s in good], +1,
                      len(pairs) - len(good), "Δz smooth − rough"))
    t = trend(rough, "delta_z", "dc", ("omega",), +1)
    out.append({"id": THINNER_LOWER, "title": "A thinner rough tube has a lower level inside: Δz rises with D_c",
                "meaning": "slope of Δz against D_c per ω (rough tube)",
                "entries": [{"at": f"ω {s['at']['omega']:g}", "estimate": s["slope"], "se": s["se"], "p": s["p"]}
                            for s in t["slices"]],
                **{k: t[k] for k in ("excluded", "sign", "combined", "combined_se", "combined_p", "agree", "oppose",
                                     "verdict")}})
    return out


def _diff(a: dict, b: dict, key: str) -> tuple:
    """a[key] − b[key] over independent replica sets: (difference, combined sem)."""
    def ms(p):
        return (p["delta_z_mean"], p["delta_z_sem"]) if key == "delta_z" else (p[key]["mean"], p[key]["sem"])
    (ma, sa), (mb, sb) = ms(a), ms(b)
    if None in (ma, sa, mb, sb):
        return None, None
    return ma - mb, math.hypot(sa, sb)


def mass_balance(summary: dict) -> dict:
    """The net flux through the mouth per period is zero in a stationary bed if grains pass only through
    the mouth (docs/MEASUREMENTS.md §4): the points where it is not, at p < SIGNIFICANCE."""
    off = [p for p in summary["points"] if (p["mouth_flux_up"]["p"] or 1.0) < SIGNIFICANCE]
    return {"points": len(summary["points"]), "off": [f"{_where(p)}, {p['walls']}" for p in off]}


def conclusion(verdicts: list[dict]) -> str:
    """One sentence from the verdicts of the links of the chain."""
    by = {v["id"]: v["verdict"] for v in verdicts}
    denser, level, thinner = by.get(FRICTION_DENSER), by.get(LEVEL_WITHOUT_FRICTION), by.get(THINNER_LOWER)
    if denser == "supported" and level == "supported" and thinner == "supported":
        return "**confirmed** on this grid: every link of the chain holds"
    if level == "contradicted" or denser == "contradicted":
        return "**contradicted** on this grid: removing the friction " + (
            "lowers the level inside" if level == "contradicted" else "does not make the inside less dense")
    held = [v["title"].split(":")[0] for v in verdicts if v["verdict"] == "supported"]
    return ("**not confirmed** on this grid: some links hold (" + "; ".join(held) + "), others are "
            "mixed or inconclusive at these error bars" if held else "**inconclusive** on this grid")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.findings", description=__doc__.split("\n\n")[0])
    p.add_argument("archive", type=Path, nargs="?", help="an archive of campaigns/conjecture.toml")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--docs", type=Path, help="the docs directory (FINDINGS.md, figures/); default docs")
    where.add_argument("--out", type=Path, help="the markdown file to write instead (figures and numbers go to "
                       "figures/ beside it)")
    p.add_argument("--check", action="store_true", help="exit 1 if FINDINGS.md is not what the stored numbers "
                   "give, or the numbers predate the current physics")
    args = p.parse_args(argv)
    from vibrobed.studies.findings_report import FIGURES, draw, render

    out = args.out or (args.docs or Path("docs")) / "FINDINGS.md"
    figures = out.parent / "figures"
    numbers = figures / NUMBERS
    if args.check:
        if not numbers.exists():
            print(f"findings are stale: {numbers} is missing", file=sys.stderr)
            return 1
        summary = json.loads(numbers.read_text())
        return check_current("FINDINGS.md", out, render(summary, list(FIGURES)), figures, FIGURES,
                             summary["physics_fingerprint"], "run campaigns/conjecture.toml again")
    if args.archive is None:
        p.error("an archive is needed unless --check")
    summary = summarise(args.archive, figures / QUICK_NUMBERS)
    figures.mkdir(parents=True, exist_ok=True)
    numbers.write_text(json.dumps(summary, indent=1, allow_nan=True) + "\n")
    names = draw(summary, figures)
    out.write_text(render(summary, names))
    print(f"wrote {out}, {numbers} and {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
