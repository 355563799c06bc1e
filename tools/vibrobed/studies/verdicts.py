"""Shared by the study reports (paper_results, findings): weighted slopes and
differences with their p values, the verdict words, and number formatting.

A claim is tested per slice of the grid (e.g. Δz against D_c at each (Γ, ω))
and over all slices by their inverse-variance combination; significant means
p < SIGNIFICANCE. Verdicts: "supported" when the combined estimate has the
claimed sign at p < SIGNIFICANCE and no slice opposes it at that level;
"mixed" when slices have significant estimates of both signs; "contradicted"
when the combined estimate has the opposite sign at p < SIGNIFICANCE;
"inconclusive" otherwise (docs/STATISTICS.md §5).
"""

from __future__ import annotations

import hashlib
import math
import sys
from pathlib import Path

import numpy as np

from vibrobed.archive import AGGREGATE_FLAGS, student_two_sided_p

SIGNIFICANCE = 0.01
# The noise floor's own systematic error, as a fraction of the floor: the spread of its bias over the
# synthetic and resampled nulls of docs/STATISTICS.md §6 (law shape at low counts, faces of one depth
# group that differ in shape, slow cages). An excess within it is inconclusive however small its sem.
FLOOR_SYSTEMATIC = 0.10
EXCLUDING_FLAGS = 1 | 2 | 4  # failures, drift, memory: the point's mean is not trusted


def fingerprint(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16] if path.exists() else ""


def weighted_slope(x, y, sem) -> tuple[float, float]:
    """Inverse-variance weighted least-squares slope of y on x, and its se."""
    x, y, sem = (np.asarray(v, dtype=float) for v in (x, y, sem))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(sem) & (sem > 0)
    if np.count_nonzero(ok) < 2 or np.ptp(x[ok]) == 0:
        return math.nan, math.nan
    w = 1.0 / sem[ok] ** 2
    xm = np.sum(w * x[ok]) / np.sum(w)
    ym = np.sum(w * y[ok]) / np.sum(w)
    sxx = np.sum(w * (x[ok] - xm) ** 2)
    return float(np.sum(w * (x[ok] - xm) * (y[ok] - ym)) / sxx), float(1.0 / math.sqrt(sxx))


def z_p(estimate: float, se: float, dof: float = 1e6) -> float:
    """Two-sided p of estimate / se (Student with `dof`; the default is the normal limit)."""
    return student_two_sided_p(estimate / se, dof) if math.isfinite(estimate) and se > 0 else math.nan


def combine(estimates: list[dict]) -> tuple[float, float, float]:
    """Inverse-variance combination of {"slope"/"estimate", "se"} entries: (mean, se, p)."""
    usable = [(e["estimate"], e["se"]) for e in estimates if math.isfinite(e["estimate"]) and e["se"] > 0]
    if not usable:
        return math.nan, math.nan, math.nan
    w = np.array([1 / se ** 2 for _, se in usable])
    mean = float(np.sum(w * [v for v, _ in usable]) / np.sum(w))
    se = float(1 / math.sqrt(np.sum(w)))
    return mean, se, z_p(mean, se)


def combine_equal(estimates: list[dict]) -> tuple[float, float, float, float]:
    """Equal-weight mean of {"estimate", "se", "n"} entries (each a mean over n replicas, se its
    sem): (mean, se, p, dof), se = sqrt(sum se_i^2) / k, p two-sided Student with the
    Welch-Satterthwaite dof of that sum. For entries whose se come from few replicas each: an
    inverse-variance combination (combine) then gives most of the weight to whichever se came
    out small by chance, and can report that one entry as the pooled result."""
    usable = [(e["estimate"], e["se"], e["n"]) for e in estimates
              if math.isfinite(e["estimate"]) and math.isfinite(e["se"]) and e["se"] > 0 and e["n"] >= 2]
    if not usable:
        return math.nan, math.nan, math.nan, math.nan
    k = len(usable)
    mean = sum(v for v, _, _ in usable) / k
    var_sum = sum(se ** 2 for _, se, _ in usable)
    dof = var_sum ** 2 / sum(se ** 4 / (n - 1) for _, se, n in usable)
    se = math.sqrt(var_sum) / k
    return mean, se, z_p(mean, se, dof), dof


def verdict(estimates: list[dict], sign: int) -> dict:
    """The verdict on a claim that each entry's estimate has `sign`, from the entries
    ({"estimate", "se", "p"}) and their combination."""
    combined, combined_se, combined_p = combine(estimates)
    usable = [e for e in estimates if math.isfinite(e["estimate"]) and e["se"] > 0]
    agree = sum(1 for e in usable if e["p"] < SIGNIFICANCE and e["estimate"] * sign > 0)
    oppose = sum(1 for e in usable if e["p"] < SIGNIFICANCE and e["estimate"] * sign < 0)
    significant = math.isfinite(combined_p) and combined_p < SIGNIFICANCE
    if agree and oppose:
        word = "mixed"
    elif significant and combined * sign < 0:
        word = "contradicted"
    elif significant and combined * sign > 0 and not oppose:
        word = "supported"
    else:
        word = "inconclusive"
    return {"sign": sign, "combined": combined, "combined_se": combined_se, "combined_p": combined_p,
            "agree": agree, "oppose": oppose, "verdict": word}


def trend(points: list[dict], value: str, along: str, fixed: tuple[str, ...], sign: int) -> dict:
    """The claim that `value` changes with `along` in direction `sign` at every
    combination of the `fixed` keys, on the points no excluding flag marks."""
    trusted = [p for p in points if not (p["flags"] or 0) & EXCLUDING_FLAGS]
    keys = sorted({tuple(p[k] for k in fixed) for p in points})
    slices = []
    for key in keys:
        sel = sorted((p for p in trusted if tuple(p[k] for k in fixed) == key), key=lambda p: p[along])
        x = [p[along] for p in sel]
        y = [p[f"{value}_mean"] if p[f"{value}_mean"] is not None else math.nan for p in sel]
        s = [p[f"{value}_sem"] if p[f"{value}_sem"] is not None else math.nan for p in sel]
        slope, se = weighted_slope(x, y, s)
        slices.append({"at": dict(zip(fixed, key)), "points": len(sel), "slope": slope, "se": se,
                       "p": z_p(slope, se)})
    v = verdict([{"estimate": s["slope"], "se": s["se"], "p": s["p"]} for s in slices], sign)
    return {"slices": slices, **v, "excluded": len(points) - len(trusted)}


def pm(mean, sem, digits=2) -> str:
    """mean ± sem at `digits` decimals; "–" for a missing mean."""
    if mean is None or not math.isfinite(mean):
        return "–"
    if sem is None or not math.isfinite(sem):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {sem:.{digits}f}"


def pval(p) -> str:
    return "–" if p is None or not math.isfinite(p) else (f"{p:.2g}" if p >= 1e-4 else "<1e-4")


def table(header: list[str], rows: list[list]) -> list[str]:
    """A markdown table and the blank line after it."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def code_label(provenance: dict) -> str:
    """The short commit an archive was made with, and whether its tree had uncommitted changes."""
    dirty = " with uncommitted changes" if provenance.get("git_dirty") == "1" else ""
    return provenance.get("git_commit", "?")[:7] + dirty


def letters(flags) -> str:
    """The one-letter codes of a grid point's flags (vibrobed.schema.AGGREGATE_FLAGS), e.g. "DT"."""
    return "".join(letter for bit, _, letter, _ in AGGREGATE_FLAGS if (flags or 0) & bit)


QUICK_NUMBERS = "quick_aggregates.json"  # the quick campaign's numbers, kept current by readme_figures_current


def check_current(what: str, doc: Path, expected: str, figures: Path, names, stored_fingerprint: str,
                  rerun: str) -> int:
    """0 when `doc` reads `expected` (rendered from its stored numbers), every figure exists and the numbers
    were measured with today's physics (the fingerprint of QUICK_NUMBERS); else 1, one line per problem."""
    problems = []
    if not doc.exists() or doc.read_text() != expected:
        problems.append(f"{doc} differs from what the stored numbers give")
    problems += [f"figure {figures / n} is missing" for n in names if not (figures / n).exists()]
    if stored_fingerprint != fingerprint(figures / QUICK_NUMBERS):
        problems.append(f"the numbers were produced by other physics (the quick campaign's numbers changed "
                        f"since): {rerun}")
    for line in problems:
        print(f"{what} is stale: {line}", file=sys.stderr)
    if not problems:
        print(f"{doc} matches its stored numbers and the current physics")
    return 1 if problems else 0
