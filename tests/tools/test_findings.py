"""The conjecture study (vibrobed.studies.findings): each link's verdict on synthetic
grids whose answer is known, flagged points left out, and the shipped
docs/FINDINGS.md against the numbers it was written from."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

from vibrobed.studies import findings
from vibrobed.studies.findings_report import render

ROOT = Path(__file__).resolve().parents[2]


def stat(mean, sem, n=8):
    p = math.erfc(abs(mean / sem) / math.sqrt(2)) if sem else None
    return {"mean": mean, "sem": sem, "n": n, "p": p}


def point(dc, omega, walls, dz, phi_in, phi_out, t_in, t_out, flags=0, flux=0.0):
    p = {"dc": dc, "omega": omega, "gamma": 5.0, "walls": walls, "delta_z_mean": dz, "delta_z_sem": 0.2,
         "done": 8, "failed": 0, "nonstationary": 0, "flags": flags}
    for key, (i, o) in {"packing_fraction": (phi_in, phi_out), "granular_temperature": (t_in, t_out),
                        "pressure": (30.0, 30.0)}.items():
        p[f"{key}_inside"], p[f"{key}_outside"] = stat(i, 0.002), stat(o, 0.002)
        p[f"{key}_difference"] = stat(i - o, 0.002)
    for key in ("tube_force_z_inner", "tube_force_z_outer", "tube_force_z_end", "tube_force_n_inner", "I"):
        p[key] = stat(1.0, 0.5)
    p["mouth_flux_up"] = stat(flux, 0.01)
    p["mouth_flux_up_phase"] = p["tube_force_z_inner_phase"] = [stat(0.0, 0.1)] * 2
    return p


def summary(points):
    return {"archive": "x.h5", "git_commit": "0" * 12, "counts": {"done": 8 * len(points)}, "case_s_total": 3600.0,
            "phases": 2, "physics_fingerprint": "", "points": points,
            "run": {k: 1 for k in findings.RUN_KEYS}}


def conjecture_holds():
    """Rough: denser and cooler inside, level rising with D_c; smooth: looser, hotter, higher level."""
    pts = []
    for omega in (3.0, 5.0):
        for dc in (18.0, 24.0, 30.0):
            pts.append(point(dc, omega, "rough", 0.5 * (dc - 24), 0.85, 0.78, 12.0, 17.0))
            pts.append(point(dc, omega, "smooth", 0.5 * (dc - 24) + 3.0, 0.80, 0.78, 16.0, 17.0))
    return pts


def verdicts(pts):
    return {v["title"].split(":")[0]: v for v in findings.claims(summary(pts))}


def test_every_link_supported_when_the_data_say_so():
    v = verdicts(conjecture_holds())
    assert {k: x["verdict"] for k, x in v.items()} == dict.fromkeys(v, "supported"), v
    assert math.isclose(v["A thinner rough tube has a lower level inside"]["combined"], 0.5, rel_tol=1e-12)
    assert math.isclose(v["Without friction the level inside is higher"]["combined"], 3.0, rel_tol=1e-12)
    assert "confirmed" in findings.conclusion(list(v.values()))


def test_the_conclusion_reads_the_links_by_id_not_by_title():
    v = list(verdicts(conjecture_holds()).values())
    assert len({x["id"] for x in v}) == len(v)
    reworded = [dict(x, title="Reworded: " + x["title"]) for x in v]
    assert findings.conclusion(reworded) == findings.conclusion(v) and "confirmed" in findings.conclusion(v)


def test_a_lower_smooth_level_contradicts_the_conjecture():
    pts = [dict(p, delta_z_mean=p["delta_z_mean"] - 6.0) if p["walls"] == "smooth" else p
           for p in conjecture_holds()]
    v = verdicts(pts)
    assert v["Without friction the level inside is higher"]["verdict"] == "contradicted"
    assert "contradicted" in findings.conclusion(list(v.values()))


def test_no_difference_is_inconclusive_and_flagged_points_are_left_out():
    pts = [dict(p, delta_z_mean=0.5 * (p["dc"] - 24)) for p in conjecture_holds()]  # smooth = rough
    pts[0] = dict(pts[0], flags=2, delta_z_mean=100.0)  # drifting: would dominate if it counted
    v = verdicts(pts)
    level = v["Without friction the level inside is higher"]
    assert level["verdict"] == "inconclusive" and level["excluded"] == 1
    assert abs(level["combined"]) < 1e-12
    assert v["A thinner rough tube has a lower level inside"]["excluded"] == 1


def test_mass_balance_names_the_points_whose_mouth_flux_is_not_zero():
    pts = conjecture_holds()
    pts[3] = dict(pts[3], mouth_flux_up=stat(-0.08, 0.01))
    balance = findings.mass_balance(summary(pts))
    assert balance["off"] == ["D_c 24, ω 3, smooth"]
    assert "D_c 24, ω 3, smooth" in render(summary(pts), [])


def test_shipped_findings_match_their_numbers():
    """docs/FINDINGS.md is what docs/figures/findings.json gives, and that was measured with today's physics."""
    r = subprocess.run([sys.executable, "-m", "vibrobed.studies.findings", "--docs", str(ROOT / "docs"), "--check"],
                       capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "tools")})
    assert r.returncode == 0, r.stderr
