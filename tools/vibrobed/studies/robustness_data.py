"""The numbers of the stiffness study (docs/ROBUSTNESS.md), from campaign archives.

Cases are grouped by physics point (Γ, ω, Dc) and stiffness scale s
(`contact.stiffness_scale`, 1 when it is not an axis); every statistic is over
the done replicas of a group, error bars are sem = sd / √n over replicas.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field

import numpy as np

from .. import archive as va

STIFFNESS_KEY = "contact.stiffness_scale"
# Rest lengths of the contacts whose overlap is a model limit (docs/MODEL.md §2).
CC_REST, CV_REST = 6.0, 4.5
PAIR_INDEX = {name: k for k, name in enumerate(va.PAIR_CLASSES)}


@dataclass
class Group:
    """The done replicas of one (Γ, ω, Dc, s)."""
    gamma: float
    omega: float
    dc: float
    s: float
    n_requested: int = 0
    n_failed: int = 0
    cols: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(next(iter(self.cols.values())).size) if self.cols else 0

    def stat(self, name: str) -> tuple[float, float, int]:
        return va.mean_sem(self.cols[name]) if name in self.cols else (math.nan, math.nan, 0)

    def mean(self, name: str) -> float:
        return self.stat(name)[0]

    def max(self, name: str) -> float:
        v = self.cols.get(name, np.array([]))
        v = v[np.isfinite(v)]
        return float(v.max()) if v.size else math.nan

    def pooled_noise_z(self) -> float:
        """Σ (I − floor) / √Σ sd²: the excess of the pooled replicas in units of
        the randomised-sign spread (the null's own width, docs/STATISTICS.md 6)."""
        e, sd = self.cols.get("excess"), self.cols.get("I_noise_sd")
        if e is None or not e.size:
            return math.nan
        ok = np.isfinite(e) & np.isfinite(sd) & (sd > 0)
        if not np.any(ok):
            return math.nan
        return float(e[ok].sum() / math.sqrt(float(np.sum(sd[ok] ** 2))))


PER_CASE = ("delta_z_mean", "I", "I_noise_floor", "I_noise_sd", "I_noise_walk", "I_noise_plateau", "max_spring_strain",
            "folded_fraction", "max_folded_grains", "containment_per_period", "max_grains_outside", "wall_s",
            "steps", "settle_steps", "dt", "window_periods", "sub_particle_steps_per_s", "omega")


def _column(a: va.Archive, name: str) -> np.ndarray:
    try:
        return np.asarray(a.case(name), dtype=float)
    except va.ArchiveError:
        return np.full(a.n_cases, np.nan)


def load(paths: list[str]) -> tuple[list[Group], list[dict]]:
    """Groups of all archives, and one description per archive (what was run)."""
    groups: dict[tuple, Group] = {}
    runs = []
    for path in paths:
        with va.open_archive(path) as a:
            params = np.asarray(a.case("params"), dtype=float).reshape(a.n_cases, -1)
            s_col = params[:, a.axes.index(STIFFNESS_KEY)] if STIFFNESS_KEY in a.axes else np.ones(a.n_cases)
            cols = {name: _column(a, name) for name in PER_CASE}
            overlap = np.asarray(a.case("max_overlap"), dtype=float).reshape(a.n_cases, -1)
            cols["overlap_cc"] = overlap[:, PAIR_INDEX["c-c"]]
            cols["overlap_cv"] = overlap[:, PAIR_INDEX["c-v"]]
            cols["excess"] = cols["I"] - cols["I_noise_floor"]
            cols["ratio"] = cols["I"] / cols["I_noise_floor"]
            period = 2 * math.pi / cols["omega"]
            cols["steps_per_period"] = np.round(period / cols["dt"])
            # Mean sub-particles held by a backstop: activations per period / steps per period.
            cols["contained_mean"] = cols["containment_per_period"] / cols["steps_per_period"]
            cols["periods"] = np.round(cols["steps"] / cols["steps_per_period"])
            cols["step_s"] = cols["wall_s"] / (cols["steps"] + cols["settle_steps"])
            status = a.status
            reserved, failed, done_code = (a.status_code(n) for n in ("reserved", "failed", "done"))
            gamma, omega, dc = a.case("gamma"), a.case("omega"), a.case("dc")
            for c in range(a.n_cases):
                key = (float(gamma[c]), float(omega[c]), float(dc[c]), float(s_col[c]))
                g = groups.setdefault(key, Group(*key))
                if status[c] != reserved:
                    g.n_requested += 1
                if status[c] == failed:
                    g.n_failed += 1
            done = status == done_code
            for key, g in groups.items():
                mine = done & (gamma == key[0]) & (omega == key[1]) & (dc == key[2]) & (s_col == key[3])
                for name, v in cols.items():
                    g.cols[name] = np.concatenate([g.cols.get(name, np.array([])), v[mine]])
            try:
                overrides = tomllib.loads(a.provenance().get("campaign_text", "")).get("set", {})
            except tomllib.TOMLDecodeError:
                overrides = {}
            runs.append({"path": path, "campaign": a.campaign_name, "set": overrides, "cases": a.n_cases, "replicas": a.replicas,
                         "done": int(np.count_nonzero(done)), "failed": int(np.count_nonzero(status == failed)),
                         "periods": float(np.nanmedian(cols["periods"][done])) if np.any(done) else math.nan,
                         "window": float(np.nanmedian(cols["window_periods"][done])) if np.any(done) else math.nan,
                         "wall_s": float(np.nansum(cols["wall_s"][done]))})
    return sorted(groups.values(), key=lambda g: (g.gamma, g.omega, -g.dc, g.s)), runs


def points(groups: list[Group]) -> list[tuple[float, float, float]]:
    return sorted({(g.gamma, g.omega, g.dc) for g in groups}, key=lambda p: (p[0], p[1], -p[2]))


def scales(groups: list[Group]) -> list[float]:
    return sorted({g.s for g in groups})


def find(groups: list[Group], gamma: float, omega: float, dc: float, s: float) -> Group | None:
    for g in groups:
        if (g.gamma, g.omega, g.dc, g.s) == (gamma, omega, dc, s):
            return g
    return None


@dataclass
class Contrast:
    """A trend of the paper at one s: value ± error of a difference of two groups."""
    name: str
    s: float
    value: float
    error: float

    @property
    def z(self) -> float:
        return self.value / self.error if self.error > 0 else math.nan


def difference(a: Group | None, b: Group | None, col: str) -> tuple[float, float]:
    """mean_a − mean_b and √(sem_a² + sem_b²)."""
    if a is None or b is None:
        return math.nan, math.nan
    (ma, sa, _), (mb, sb, _) = a.stat(col), b.stat(col)
    return ma - mb, math.hypot(sa, sb)


def trends(groups: list[Group]) -> list[Contrast]:
    """The paper's trends at the two ends of each axis, per s (where the data has both ends)."""
    out = []
    for s in scales(groups):
        for dc in (30.0, 18.0):
            v, e = difference(find(groups, 5.0, 3.0, dc, s), find(groups, 5.0, 5.0, dc, s), "excess")
            out.append(Contrast(f"I − floor: ω 3 minus ω 5 (Γ 5, Dc {dc:g})", s, v, e))
        for omega in (3.0, 5.0):
            v, e = difference(find(groups, 5.0, omega, 18.0, s), find(groups, 5.0, omega, 30.0, s), "delta_z_mean")
            out.append(Contrast(f"Δz: Dc 18 minus Dc 30 (Γ 5, ω {omega:g})", s, v, e))
        v, e = difference(find(groups, 7.0, 3.0, 30.0, s), find(groups, 5.0, 3.0, 30.0, s), "excess")
        out.append(Contrast("I − floor: Γ 7 minus Γ 5 (ω 3, Dc 30)", s, v, e))
        v, e = difference(find(groups, 7.0, 3.0, 30.0, s), find(groups, 5.0, 3.0, 30.0, s), "delta_z_mean")
        out.append(Contrast("Δz: Γ 7 minus Γ 5 (ω 3, Dc 30)", s, v, e))
    return [c for c in out if math.isfinite(c.value)]


def verdict(reference: Contrast | None, c: Contrast) -> str:
    """How a trend at s compares with s = 1: the sign, and > 2 errors or not."""
    sig = math.isfinite(c.z) and abs(c.z) > 2
    if reference is None or not math.isfinite(reference.value):
        return "significant" if sig else "not significant"
    same = (c.value > 0) == (reference.value > 0)
    ref_sig = math.isfinite(reference.z) and abs(reference.z) > 2
    if c.s == reference.s:
        return "significant at s = 1" if sig else "not significant at s = 1"
    if same and sig:
        return "holds (same sign, > 2 errors)" if ref_sig else "appears (same sign as s = 1, now > 2 errors)"
    if not same and sig:
        return "reversed (> 2 errors)"
    return "same sign, < 2 errors" if same else "opposite sign, < 2 errors"


def best_throughput(groups: list[Group], s: float) -> float:
    """Sub-particle steps per second of the least-loaded case at s (the machine was shared)."""
    v = [g.max("sub_particle_steps_per_s") for g in groups if g.s == s and g.n]
    v = [x for x in v if math.isfinite(x)]
    return max(v) if v else math.nan


PAPER_PERIODS = 140  # run.periods of campaigns/scenes/maeno1995.toml


def paper_case_steps(s: float, omega: float = 3.0) -> int:
    """Steps of one case of campaigns/maeno1995.toml at s: 60 time units of settling, a 20-period
    pre-shake at ω 3 and PAPER_PERIODS periods at ω, with the scene's run.dt = 1e-3 divided by √s."""
    dt = 1e-3 / math.sqrt(s)

    def steps_per_period(w: float) -> int:
        return round(2 * math.pi / w / dt)

    return round(60.0 / dt) + 20 * steps_per_period(3.0) + PAPER_PERIODS * steps_per_period(omega)


def paper_grid_cost(groups: list[Group], s: float, replicas: int, sub_particles: int = 1000) -> float:
    """Core-seconds of the paper campaign (Γ × ω × Dc = 3 × 3 × 3, with and without tube) at s and the
    best throughput this study measured at s."""
    rate = best_throughput(groups, s)
    steps = sum(paper_case_steps(s, omega) for omega in (3.0, 4.0, 5.0)) * 3 * 3 * 2 * replicas
    return steps * sub_particles / rate


def to_json(groups: list[Group], runs: list[dict]) -> dict:
    """The numbers the page is written from (NaN as null), for docs/figures/robustness.json."""
    def values(v):
        return [float(x) if math.isfinite(x) else None for x in np.asarray(v, dtype=float)]

    def plain(x):
        return float(x) if isinstance(x, (float, np.floating)) and math.isfinite(x) else (
            None if isinstance(x, (float, np.floating)) else x)

    return {"runs": [{k: plain(v) for k, v in r.items()} for r in runs],
            "groups": [{"gamma": g.gamma, "omega": g.omega, "dc": g.dc, "s": g.s, "n_requested": g.n_requested,
                        "n_failed": g.n_failed, "cols": {k: values(v) for k, v in g.cols.items()}} for g in groups]}


def from_json(data: dict) -> tuple[list[Group], list[dict]]:
    groups = [Group(d["gamma"], d["omega"], d["dc"], d["s"], d["n_requested"], d["n_failed"],
                    {k: np.array([math.nan if x is None else x for x in v], dtype=float) for k, v in d["cols"].items()})
              for d in data["groups"]]
    runs = [{k: (math.nan if v is None else v) for k, v in r.items()} for r in data["runs"]]
    return groups, runs
