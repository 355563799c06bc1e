"""The preparation study (vibrobed.studies.preparation, docs/PREPARATION.md): the
page from a real sweep over init.settle_dt_factor, its statistics on known
values, and the shipped page against its stored numbers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SHORT, campaign_text, sweep
from vibrobed import archive as va
from vibrobed import stats
from vibrobed.studies import preparation as prep
from vibrobed.studies import preparation_long as plong
from vibrobed.studies import verdicts

CAMPAIGN = campaign_text("preptest", 3, 777, '"drive.gamma" = [5.0]\n"init.settle_dt_factor" = [1.0, 5.0]\n')


@pytest.fixture(scope="module")
def prep_archive(vibrobed, work) -> Path:
    return sweep(vibrobed, work / "preparation", "preptest", CAMPAIGN)


LONG_SET = {k: v for k, v in SHORT.items() if k != "init.preshake_periods"} | {"run.periods": 12.0}
LONG_CAMPAIGN = campaign_text("preplongtest", 2, 778, '"init.preshake_periods" = [2, 0]\n"tube.columns" = [true, false]\n',
                              LONG_SET)
SMALL = {"block": 4, "shipped": (1, 5), "late": 4}  # 12 periods: 3 blocks, window 1-4, late 8-11


@pytest.fixture(scope="module")
def long_archive(vibrobed, work) -> Path:
    return sweep(vibrobed, work / "preparation_long", "preplongtest", LONG_CAMPAIGN)


def test_long_runs_give_block_means_and_late_changes_of_the_archives_series(long_archive):
    data = plong.numbers(str(long_archive), **SMALL)
    row = plong.row_numbers([str(long_archive)], **SMALL)
    assert len(data["pairs"]) == 2 and len(row["points"]) == 4  # tube and no tube, each paired by pre-shake
    with va.open_archive(str(long_archive)) as a:
        series = np.asarray(a.case("delta_z"), dtype=float)
        for p in row["points"]:
            g = next(g for g in range(a.grid_points) if a.grid_values(g) == p["axes"])
            cases = a.cases_of(g)
            assert p["n"] == 2 and len(p["blocks"]) == 3
            assert p["blocks"][1][0] == pytest.approx(float(np.mean(series[cases, 4:8])), rel=1e-12)
            assert p["shipped"][0] == pytest.approx(float(np.mean(series[cases, 1:5])), rel=1e-12)
            change = series[cases, 8:12].mean(axis=1) - series[cases, 1:5].mean(axis=1)
            assert p["late_minus_shipped"][0] == pytest.approx(float(change.mean()), rel=1e-12)
    for pair in data["pairs"]:
        assert pair["shaken"]["axes"]["init.preshake_periods"] == 2
        assert pair["none"]["axes"]["init.preshake_periods"] == 0
        assert pair["shaken"]["axes"]["tube.columns"] == pair["none"]["axes"]["tube.columns"]
        g, e = plong.gap(pair, 2)
        assert g == pytest.approx(pair["shaken"]["blocks"][2][0] - pair["none"]["blocks"][2][0])
    lines = plong.section(data, "figures") + plong.row_section(row)
    assert "## 5. Do the two preparations meet?" in lines and "## 6. Is the shipped window long enough at ω 3?" in lines
    assert any(line.startswith("| Γ 5, ω 3, no tube (at the D_c 30 place) |") for line in lines)


def test_long_archive_too_short_or_without_the_axis_is_refused(long_archive, campaign_archive):
    with pytest.raises(va.ArchiveError, match="too short"):
        plong.row_numbers([str(long_archive)])  # 12 periods against the shipped window 60-139
    with pytest.raises(va.ArchiveError, match="init.preshake_periods"):
        plong.numbers(str(campaign_archive), **SMALL)


def test_gap_readings():
    def pair(shipped_gap, last_gap, sem=1.0):
        side = lambda m: {"shipped": [m, sem / math.sqrt(2)], "blocks": [[0.0, 1.0], [m, sem / math.sqrt(2)]]}  # noqa: E731
        shaken = side(0.0)
        shaken["shipped"][0], shaken["blocks"][1][0] = shipped_gap, last_gap
        return {"none": side(0.0), "shaken": shaken}
    assert plong.reading(pair(5.0, 1.0)) == "closes"
    assert plong.reading(pair(5.0, 4.0)) == "stays"
    assert plong.reading(pair(1.0, 1.0)) == "inconclusive"  # never apart beyond 3 sem
    assert plong.reading(pair(5.0, 2.5)) == "inconclusive"


def test_equal_weight_pool_is_not_taken_over_by_one_small_sem():
    # Eight points move up by 0.2 with sems of 0.2; one moves down by 0.2 with a sem of 0.02 (a
    # sem that 6 replicas can give by chance). Inverse-variance weights make the pool that one point.
    changes = [{"estimate": 0.2, "se": 0.2, "n": 6}] * 8 + [{"estimate": -0.2, "se": 0.02, "n": 6}]
    iv_mean, _, _ = verdicts.combine(changes)
    assert iv_mean < 0
    mean, se, p, dof = verdicts.combine_equal(changes)
    assert mean == pytest.approx((8 * 0.2 - 0.2) / 9)
    assert se == pytest.approx(math.sqrt(8 * 0.2 ** 2 + 0.02 ** 2) / 9)
    # Welch-Satterthwaite: (sum se^2)^2 / sum se^4 / (n - 1)
    assert dof == pytest.approx((8 * 0.04 + 0.0004) ** 2 / ((8 * 0.2 ** 4 + 0.02 ** 4) / 5))
    assert p == pytest.approx(stats.student_two_sided_p(mean / se, dof))
    # Equal sems and n: the dof is the replicas' k (n - 1), the se that of a mean of k means.
    mean, se, p, dof = verdicts.combine_equal([{"estimate": 1.0, "se": 0.5, "n": 6}] * 4)
    assert (mean, se, dof) == pytest.approx((1.0, 0.25, 20.0))
    assert all(math.isnan(v) for v in verdicts.combine_equal([{"estimate": 1.0, "se": 0.5, "n": 1}]))  # one replica


def test_window_rows_flag_moves_by_their_student_p(long_archive):
    row = plong.row_numbers([str(long_archive)], **SMALL)
    text = "\n".join(plong.row_section(row))
    moved = [p for p in row["points"] if verdicts.z_p(*p["late_minus_shipped"], p["n"] - 1) < plong.MOVED_P]
    assert f"with {len(row['points'])} points" in text and "expected by chance alone" in text
    if moved:
        assert f"at {len(moved)} of {len(row['points'])} points" in text
    else:
        assert f"At none of the {len(row['points'])} points" in text
    assert "pooled change (equal weights)" in text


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
