"""campaign.case_seed, the seed of a one-case campaign as given (what `vibrobed run
--out` stores so that a plain rerun reproduces the --seed it ran with): refused
in any campaign of more than one case, and it cannot be combined with run.seed."""

import h5py
import pytest

import reliability_helpers as rh


def campaign_with(tmp_path, replicas, axes, extra=""):
    text = rh.grid_campaign_text("seeded", replicas).replace("seed = 20260101\n",
                                                             "seed = 20260101\ncase_seed = 42\n")
    if not axes:
        text = text[:text.index("[axes]")]
    path = tmp_path / "seeded.toml"
    path.write_text(text + extra)
    return path


@pytest.mark.parametrize("replicas, axes", [(2, False), (1, True), (3, True)])
def test_case_seed_is_refused_in_a_campaign_of_several_cases(replicas, axes, tmp_path):
    campaign = campaign_with(tmp_path, replicas, axes)
    r = rh.vibrobed("sweep", campaign, "--out", tmp_path / "x.h5", cwd=tmp_path)
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and "seeded.toml:6" in lines[0] and "campaign.case_seed" in lines[0] and "one case" in lines[0], r
    assert not (tmp_path / "x.h5").exists() and not list(tmp_path.glob("x.h5*"))


@pytest.mark.parametrize("value", ["-1", "9223372036854775808", "1.5", '"7"'])
def test_case_seed_outside_its_range_is_refused(value, tmp_path):
    campaign = campaign_with(tmp_path, 1, False)
    campaign.write_text(campaign.read_text().replace("case_seed = 42", f"case_seed = {value}"))
    r = rh.vibrobed("sweep", campaign, "--out", tmp_path / "x.h5", cwd=tmp_path)
    assert r.code == rh.EXIT_BAD_INPUT and len(r.vibrobed_lines()) == 1 and "seeded.toml:6" in r.err, r


def test_one_case_campaign_runs_with_its_case_seed(tmp_path):
    campaign = campaign_with(tmp_path, 1, False)
    out = tmp_path / "one.h5"
    r = rh.vibrobed("sweep", campaign, "--out", out, cwd=tmp_path)
    assert r.code == rh.EXIT_DONE, r
    with h5py.File(out, "r") as f:
        assert list(f["cases/seed"][()]) == [42]
