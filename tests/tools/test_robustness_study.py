"""The stiffness-study page (vibrobed.studies.robustness) from a real campaign
archive: every section is written, the numbers are the archive's, and a
2-replica campaign is called a reduced study."""

from __future__ import annotations

from pathlib import Path

import pytest
from vibrobed import archive as va
from vibrobed.studies import robustness
from vibrobed.studies.robustness_data import load


def test_robustness_page_from_an_archive(campaign_archive, tmp_path):
    doc, figures = tmp_path / "ROBUSTNESS.md", tmp_path / "figures"
    assert robustness.main([str(campaign_archive), "--doc", str(doc), "--figures", str(figures)]) == 0
    text = doc.read_text()
    for heading in ("## What was run", "## 1. Is I above its noise floor?", "## 2. Do the paper's trends",
                    "## 3. Where the soft model stops being granular", "## 4. What stiffness costs"):
        assert heading in text, heading
    assert "**This is a reduced study.**" in text  # 2 replicas, 3-period windows
    for name in ("robustness_observables.png", "robustness_limits.png", "robustness_cost.png"):
        assert (figures / name).stat().st_size > 1000, name
        assert f"figures/{name}" in text
    groups, runs = load([str(campaign_archive)])
    assert runs[0]["done"] == 8 and len(groups) == 4 and all(g.s == 1.0 and g.n == 2 for g in groups)
    with va.open_archive(str(campaign_archive)) as a:
        stored = a.stored_aggregates()
        for g in groups:
            k = next(i for i in range(a.grid_points)
                     if tuple(a.grid_params[i]) == (g.gamma, g.dc))
            assert g.mean("excess") == pytest.approx(float(stored["I_excess_mean"][k]), rel=1e-12)
            assert va.format_mean_sem(*g.stat("excess")[:2], None, digits=3) in text


def test_robustness_refuses_a_missing_archive(tmp_path, capsys):
    assert robustness.main([str(tmp_path / "nope.h5"), "--doc", str(tmp_path / "R.md")]) == 2
    assert "nope.h5" in capsys.readouterr().err


def test_robustness_numbers_round_trip(campaign_archive, tmp_path):
    """The page written from an archive is the page rendered from its stored numbers (--check passes),
    and a changed number makes --check fail."""
    doc, figures = tmp_path / "ROBUSTNESS.md", tmp_path / "figures"
    assert robustness.main([str(campaign_archive), "--doc", str(doc), "--figures", str(figures)]) == 0
    assert robustness.main(["--check", "--doc", str(doc), "--figures", str(figures)]) == 0
    numbers = figures / robustness.NUMBERS
    data = numbers.read_text()
    numbers.write_text(data.replace('"n_failed": 0', '"n_failed": 1', 1))
    assert robustness.main(["--check", "--doc", str(doc), "--figures", str(figures)]) == 1


def test_shipped_robustness_page_is_current():
    """docs/ROBUSTNESS.md is what docs/figures/robustness.json gives, measured with today's physics
    (the fingerprint of the quick campaign's numbers, which readme_figures_current keeps current)."""
    docs = Path(__file__).resolve().parents[2] / "docs"
    assert robustness.main(["--check", "--doc", str(docs / "ROBUSTNESS.md"), "--figures", str(docs / "figures")]) == 0
