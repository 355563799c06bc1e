"""The preparation study (vibrobed.studies.preparation, docs/PREPARATION.md): the
page from a real sweep over init.settle_dt_factor, its statistics on known
values, and the shipped page against its stored numbers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENE, SHORT, sweep
from vibrobed import archive as va
from vibrobed.studies import preparation as prep

CAMPAIGN = f"""\
[campaign]
name = "preptest"
scene = "{SCENE}"
replicas = 3
seed = 777

[set]
{chr(10).join(f'"{k}" = {v}' for k, v in SHORT.items())}

[axes]
"drive.gamma" = [5.0]
"init.settle_dt_factor" = [1.0, 5.0]
"""


@pytest.fixture(scope="module")
def prep_archive(vibrobed, work) -> Path:
    return sweep(vibrobed, work / "preparation", "preptest", CAMPAIGN)


def test_page_from_a_real_sweep_carries_the_archives_numbers(prep_archive, tmp_path):
    docs = tmp_path / "docs"
    assert prep.main([str(prep_archive), "--docs", str(docs)]) == 0
    text = (docs / prep.PAGE).read_text()
    for heading in ("## What was run", "## 1. The same bed?", "## 2. The same checks?", "## 3. What it saves",
                    "## Reading"):
        assert heading in text, heading
    data = prep.numbers(str(prep_archive))
    (pair,) = data["pairs"]
    assert pair["value"] == 5.0 and pair["base"]["n"] == 3 and pair["other"]["n"] == 3
    # The settling stages take a fifth of the steps (drag 10 + free 5 time units here).
    assert abs(pair["other"]["settle_steps"] - pair["base"]["settle_steps"] / 5) <= 1
    assert pair["base"]["steps"] == pair["other"]["steps"]  # the run itself is the same
    with va.open_archive(str(prep_archive)) as a:
        factor = np.array([a.grid_values(int(g))["init.settle_dt_factor"] for g in a.case("grid_index")])
        dz = np.asarray(a.case("delta_z_mean"), dtype=float)
        assert pair["other"]["delta_z_mean"][0] == pytest.approx(float(np.mean(dz[factor == 5.0])), rel=1e-12)
        assert pair["base"]["delta_z_mean"][0] == pytest.approx(float(np.mean(dz[factor == 1.0])), rel=1e-12)


def test_check_passes_on_the_written_page_and_fails_on_a_changed_number(prep_archive, tmp_path):
    docs = tmp_path / "docs"
    assert prep.main([str(prep_archive), "--docs", str(docs)]) == 0
    assert prep.main(["--docs", str(docs), "--check"]) == 0
    numbers = docs / "figures" / prep.NUMBERS
    numbers.write_text(numbers.read_text().replace('"n": 3', '"n": 4', 1))
    assert prep.main(["--docs", str(docs), "--check"]) == 1


def test_an_archive_without_the_factor_axis_is_refused(campaign_archive, tmp_path, capsys):
    assert prep.main([str(campaign_archive), "--docs", str(tmp_path)]) == 2
    assert "init.settle_dt_factor" in capsys.readouterr().err


def test_chi2_survival_at_known_values():
    assert prep.chi2_sf(3.841459, 1) == pytest.approx(0.05, abs=1e-6)
    assert prep.chi2_sf(18.307038, 10) == pytest.approx(0.05, abs=1e-6)
    assert prep.chi2_sf(2.0, 2) == pytest.approx(math.exp(-1.0), rel=1e-12)  # k = 2: exp(-x / 2)
    assert prep.chi2_sf(40.0, 2) == pytest.approx(math.exp(-20.0), rel=1e-9)
    assert prep.chi2_sf(0.0, 5) == 1.0


def _pair(fine_mean, coarse_mean, sem=1.0):
    side = lambda m: {"delta_z_mean": [m, sem]}  # noqa: E731
    return {"base": side(fine_mean), "other": side(coarse_mean)}


def test_comparison_sees_a_common_shift_and_pair_by_pair_differences():
    rng = np.random.default_rng(5)
    noise = rng.normal(0, math.sqrt(2), size=16)
    same = prep.comparison([_pair(0.0, e) for e in noise], "delta_z_mean")
    assert same["same"] and same["dof"] == 16
    shifted = prep.comparison([_pair(0.0, e + 3.0) for e in noise], "delta_z_mean")
    assert not shifted["same"] and shifted["shift_p"] < 1e-6
    assert shifted["shift"] == pytest.approx(3.0 + float(np.mean(noise)), rel=1e-12)
    # Opposite differences cancel in the shift but not in Σ z².
    alternating = prep.comparison([_pair(0.0, e + (6.0 if k % 2 else -6.0)) for k, e in enumerate(noise)],
                                  "delta_z_mean")
    assert alternating["shift_p"] > 0.01 and alternating["chi2_p"] < 1e-6 and not alternating["same"]


def test_relative_comparison_is_the_ratio_less_one():
    c = prep.comparison([_pair(200.0, 220.0, sem=2.0), _pair(100.0, 110.0, sem=1.0)], "delta_z_mean", relative=True)
    assert [r["estimate"] for r in c["rows"]] == pytest.approx([0.1, 0.1])
    assert c["rows"][0]["se"] == pytest.approx(1.1 * math.hypot(0.01, 2.0 / 220.0))
    assert c["shift"] == pytest.approx(0.1) and c["shift_p"] < 1e-6


def test_preshake_reading_names_points_apart_in_both_sets_and_drifting_points():
    def pair(factor, base, other, flags=0):
        group = lambda m, f: {"delta_z_mean": [m, 0.5], "delta_z_halves_diff": [0.0, 0.3],  # noqa: E731
                              "delta_z_halves_p": 0.5, "memory": [0.0, 0.1], "flags": f}
        return {"at": {"drive.gamma": 5.0, "drive.omega": 5.0, "tube.dc": 18.0, prep.FACTOR_KEY: factor},
                "value": 20.0, "base": group(base, 0), "other": group(other, flags)}
    lines, reading = prep._preshake([pair(1.0, -8.0, -1.0, flags=prep.DRIFT_FLAG), pair(5.0, -8.0, -1.5)])
    assert "## 4. What the pre-shake changes" in lines
    assert "at: Γ 5, ω 5, D_c 18." in reading[0]
    assert "flags drift (D) at: Γ 5, ω 5, D_c 18, pre-shake:" in reading[1]
    # Apart in one set only: not named.
    _, reading = prep._preshake([pair(1.0, -8.0, -1.0), pair(5.0, -8.0, -7.5)])
    assert reading == []


def test_shipped_preparation_page_is_current():
    """docs/PREPARATION.md is what docs/figures/preparation.json gives, measured with today's physics."""
    docs = Path(__file__).resolve().parents[2] / "docs"
    assert prep.main(["--docs", str(docs), "--check"]) == 0
