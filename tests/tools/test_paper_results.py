"""The paper-results study (vibrobed.studies.paper_results): the weighted slope
against its closed form, the verdict rules on synthetic grids whose answer is
known, and the shipped docs/RESULTS.md against the numbers it was written from."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from vibrobed.studies import paper_results as pr
from vibrobed.studies import verdicts

ROOT = Path(__file__).resolve().parents[2]


def test_weighted_slope_equal_weights_is_least_squares():
    x, y = [18.0, 24.0, 30.0], [1.0, 2.0, 4.0]
    slope, se = verdicts.weighted_slope(x, y, [0.5, 0.5, 0.5])
    assert math.isclose(slope, np.polyfit(x, y, 1)[0], rel_tol=1e-12)
    # se of an inverse-variance slope: 1 / sqrt(sum (x - mean)^2 / sem^2) = 0.5 / sqrt(72)
    assert math.isclose(se, 0.5 / math.sqrt(72.0), rel_tol=1e-12)


def test_weighted_slope_needs_two_points_with_errors():
    assert all(math.isnan(v) for v in verdicts.weighted_slope([1.0], [2.0], [0.1]))
    assert all(math.isnan(v) for v in verdicts.weighted_slope([1.0, 2.0], [2.0, 3.0], [0.1, float("nan")]))


def grid(delta_z, sem=0.3, flags=0):
    """3 x 3 x 3 tube points with Δz = delta_z(gamma, omega, dc)."""
    return [{"gamma": g, "omega": w, "dc": d, "tube": True, "delta_z_mean": delta_z(g, w, d), "delta_z_sem": sem,
             "I_mean": None, "I_sem": None, "flags": flags(g, w, d) if callable(flags) else flags}
            for g in (5.0, 6.0, 7.0) for w in (3.0, 4.0, 5.0) for d in (18.0, 24.0, 30.0)]


def test_a_clear_trend_is_supported_and_its_opposite_contradicted():
    pts = grid(lambda g, w, d: 0.5 * (d - 24.0))
    assert verdicts.trend(pts, "delta_z", "dc", ("gamma", "omega"), +1)["verdict"] == "supported"
    assert verdicts.trend(pts, "delta_z", "dc", ("gamma", "omega"), -1)["verdict"] == "contradicted"


def test_noise_without_a_trend_is_inconclusive():
    rng = np.random.default_rng(3)
    noise = {(g, w, d): rng.normal(0, 0.3) for g in (5.0, 6.0, 7.0) for w in (3.0, 4.0, 5.0)
             for d in (18.0, 24.0, 30.0)}
    t = verdicts.trend(grid(lambda g, w, d: noise[(g, w, d)]), "delta_z", "dc", ("gamma", "omega"), +1)
    assert t["verdict"] == "inconclusive", t


def test_slices_that_disagree_are_mixed():
    t = verdicts.trend(grid(lambda g, w, d: (d - 24.0) * (1.0 if g < 7 else -3.0)), "delta_z", "dc",
                 ("gamma", "omega"), +1)
    assert t["verdict"] == "mixed" and t["agree"] == 6 and t["oppose"] == 3


def test_flagged_points_are_left_out_and_counted():
    # Only the drifting points carry the trend: without them nothing is left to see.
    t = verdicts.trend(grid(lambda g, w, d: 0.0 if d != 30.0 else 5.0, flags=lambda g, w, d: 2 if d == 30.0 else 0),
                 "delta_z", "dc", ("gamma", "omega"), +1)
    assert t["excluded"] == 9 and t["verdict"] == "inconclusive"


def test_tube_effect_subtracts_the_control_at_the_same_place():
    pts = [{"gamma": 5.0, "omega": 3.0, "dc": 30.0, "tube": True, "delta_z_mean": 2.0, "delta_z_sem": 0.3,
            "flags": 0},
           {"gamma": 5.0, "omega": 3.0, "dc": 30.0, "tube": False, "delta_z_mean": 0.5, "delta_z_sem": 0.4,
            "flags": 4}]
    (e,) = pr.tube_effect(pts)
    assert e["delta_z_mean"] == 1.5 and math.isclose(e["delta_z_sem"], 0.5) and e["flags"] == 4


def test_shipped_results_match_their_numbers_and_the_current_physics():
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT / "tools"))
    p = subprocess.run([sys.executable, "-m", "vibrobed.studies.paper_results", "--docs", str(ROOT / "docs"),
                        "--check"], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr


def test_a_floor_that_fails_its_own_check_makes_the_excess_trend_not_testable():
    """I − floor below −2 sem at most points cannot happen with an unbiased floor: its trend gets no verdict;
    one such point in 27 (chance) leaves the verdict to the data."""
    def points(below):
        pts = grid(lambda g, w, d: 0.0)
        for k, p in enumerate(pts):
            p.update(I_mean=1000.0 / p["omega"], I_sem=10.0, I_noise_floor_mean=1000.0 / p["omega"],
                     I_excess_mean=-100.0 if k in below else 50.0 * (5.0 - p["omega"]), I_excess_sem=20.0)
        return {"points": pts}

    def excess(summary):
        return next(c for c in pr.claims(summary) if "noise floor" in c["title"])

    assert pr.floor_biased(points(range(20))["points"]) and excess(points(range(20)))["verdict"] == "not testable"
    chance = points([6])  # Γ 5, ω 5, D_c 18: below its floor, and on the trend's side
    assert not pr.floor_biased(chance["points"])
    assert excess(chance)["verdict"] == "supported"  # I − floor falls with ω by 50 per unit
    assert "I_excess" not in str([c["title"] for c in pr.claims({"points": grid(lambda g, w, d: 0.0)})])
