"""Per grid point statistics and checks computed from an archive's case rows,
like ComputeAggregates() in src/archive/aggregates.cpp (docs/STATISTICS.md §2, §6).
Archive.compute_aggregates() calls it."""

from __future__ import annotations

import math

import numpy as np

from .schema import SIGNIFICANCE
from .stats import mean_is_zero_p as _mean_is_zero_p, slope_test as _slope_test

# Schema-3 aggregates: I against its noise floor (docs/STATISTICS.md 6) and the model limits.
LIMIT_AGGREGATES = ("I_noise_floor_mean", "I_excess_mean", "I_excess_sem", "folded_fraction_mean",
                    "containment_per_period_mean")


def _finite_mean(v: np.ndarray) -> float:
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else math.nan


def _noise_and_limits(out: dict, g: int, flux, floor, folded, contained) -> None:
    """Like ComputeAggregates(): mean floor, mean and sem over replicas of I - floor, mean limits."""
    excess = (flux - floor)[np.isfinite(flux - floor)]
    out["I_noise_floor_mean"][g] = _finite_mean(floor)
    out["I_excess_mean"][g] = excess.mean() if excess.size else math.nan
    out["I_excess_sem"][g] = excess.std(ddof=1) / math.sqrt(excess.size) if excess.size >= 2 else math.nan
    out["folded_fraction_mean"][g] = _finite_mean(folded)
    out["containment_per_period_mean"][g] = _finite_mean(contained)


def compute_aggregates(self) -> dict[str, np.ndarray]:
    """Per grid point statistics and checks over the done cases, like
    ComputeAggregates() in src/archive/aggregates.cpp (docs/STATISTICS.md 2)."""
    G = self.grid_points
    f64 = ("delta_z_mean", "delta_z_sd", "delta_z_sem", "I_mean", "I_sd", "I_sem", "failure_fraction",
           "delta_z_halves_p", "I_halves_p", "memory_slope", "memory_slope_se", "memory_p") + LIMIT_AGGREGATES
    out = {k: np.full(G, np.nan) for k in f64}
    for k in ("delta_z_n", "I_n", "done", "failed", "requested", "nonstationary", "flags"):
        out[k] = np.zeros(G, dtype=int)
    gi = self.case("grid_index").astype(int)
    is_done, is_failed, is_reserved = self.has_status("done"), self.has_status("failed"), self.has_status("reserved")
    dz, flux = self.case("delta_z_mean"), self.case("I")
    initial = self.case("initial_delta_z")
    halves = {"delta_z": self.case("delta_z_halves_diff"), "I": self.case("I_period_halves_diff")}
    flags = np.nan_to_num(self.case("stationarity_flags")).astype(int)
    modified = np.nan_to_num(self.case("modified")).astype(int) if self.schema_version >= 2 else \
        np.zeros(self.n_cases, dtype=int)
    floor, folded = self.case("I_noise_floor"), self.case("folded_fraction")
    if self.schema_version >= 4:
        # Rows extend copied from an archive before schema 4 carry the older floor (no plateau):
        # left out, as src/archive/archive_read.cpp does.
        floor = np.where(np.isfinite(self.case("I_noise_plateau")), floor, np.nan)
    contained = self.case("containment_per_period")
    for g in range(G):
        mine = gi == g
        out["done"][g] = np.count_nonzero(mine & is_done)
        out["failed"][g] = np.count_nonzero(mine & is_failed)
        out["requested"][g] = np.count_nonzero(mine & ~is_reserved)
        sel = mine & is_done
        out["nonstationary"][g] = np.count_nonzero(sel & (flags != 0))
        for name, col in (("delta_z", dz), ("I", flux)):
            v = col[sel]
            v = v[np.isfinite(v)]
            out[f"{name}_n"][g] = v.size
            if v.size:
                out[f"{name}_mean"][g] = v.mean()
            if v.size >= 2:
                out[f"{name}_sd"][g] = v.std(ddof=1)
                out[f"{name}_sem"][g] = out[f"{name}_sd"][g] / math.sqrt(v.size)
            out[f"{name}_halves_p"][g] = _mean_is_zero_p(halves[name][sel])
        _noise_and_limits(out, g, flux[sel], floor[sel], folded[sel], contained[sel])
        total = out["done"][g] + out["failed"][g]
        if total:
            out["failure_fraction"][g] = out["failed"][g] / total
        out["memory_slope"][g], out["memory_slope_se"][g], out["memory_p"][g] = _slope_test(initial[sel], dz[sel])
        bits = 0
        if out["failure_fraction"][g] > 0.1:
            bits |= 1
        if out["delta_z_halves_p"][g] < SIGNIFICANCE or out["I_halves_p"][g] < SIGNIFICANCE:
            bits |= 2
        if out["memory_p"][g] < SIGNIFICANCE:
            bits |= 4
        if out["done"][g] < 3:
            bits |= 16
        if np.any(modified[sel] != 0):
            bits |= 32
        out["flags"][g] = bits
    out["source"] = "computed"
    return out
