"""The command line's conventions: did-you-mean, --version, sweep --dry-run,
--where with full and short keys, rerun --set (run-control keys freely,
physics keys only with --allow-physics-change, then marked modified)."""

import re
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (DONE, EXIT_BAD_INPUT, EXIT_DONE, FAILED, SCENE, TIMING_COLUMNS, read_group, same_bits,
                                sha256, status_json, vibrobed, write_campaign)


def test_mistyped_command_suggests_the_closest(tmp_path):
    r = vibrobed("swep", "campaigns/quick.toml", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT, r
    assert "unknown command 'swep', did you mean 'sweep'?" in r.err, r
    r = vibrobed("frobnicate", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT and "unknown command 'frobnicate'" in r.err and "did you mean" not in r.err, r
    r = vibrobed(cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT and "a command is required" in r.err, r


def test_version_names_version_commit_and_build(tmp_path):
    r = vibrobed("--version", cwd=tmp_path)
    assert r.code == 0, r
    assert re.match(r"vibrobed \d+\.\d+\.\d+ \(git ([0-9a-f]{40}|unknown)(-dirty)?, \w+ build, ", r.out), r.out


def test_version_names_the_commit_the_binary_was_built_from(tmp_path):
    """The commit is read at build time (src/campaign/git_revision.cmake): read once at configure time, every
    build after a commit named the old commit, and so did the provenance of the archives it wrote."""
    from vibrobed_testlib import SOURCE_DIR
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=SOURCE_DIR, capture_output=True, text=True)
    if head.returncode != 0:
        pytest.skip("the source tree is not a git checkout")
    r = vibrobed("--version", cwd=tmp_path)
    assert f"(git {head.stdout.strip()}" in r.out, (r.out, "rebuild: the binary is older than HEAD")


def test_verbose_and_quiet(tmp_path):
    r = vibrobed("-v", "status", tmp_path / "missing.h5", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT and "command line: " in r.err, r
    r = vibrobed("-q", "status", tmp_path / "missing.h5", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT and "command line: " not in r.err, r
    assert vibrobed("-v", "-q", "status", "x.h5", cwd=tmp_path).code == EXIT_BAD_INPUT


def test_bad_lane_path_is_bad_input(tmp_path):
    # VIBROBED_LANES forces a lane path of the force kernels (include/vibrobed/core/lanes.hpp).
    r = vibrobed("run", SCENE, cwd=tmp_path, env={"VIBROBED_LANES": "3"})
    assert r.code == EXIT_BAD_INPUT, r
    assert "VIBROBED_LANES=3: expected 2, 4 or 8" in r.err and len(r.err.strip().splitlines()) == 1, r
    assert not list(tmp_path.iterdir()), "nothing written"


def test_dry_run_prints_the_plan_and_creates_nothing(tmp_path):
    campaign = write_campaign(tmp_path, name="plan")
    before = sorted(p.name for p in tmp_path.iterdir())
    r = vibrobed("sweep", campaign, "--out", tmp_path / "plan.h5", "--dry-run", cwd=tmp_path)
    assert r.code == EXIT_DONE, r
    assert sorted(p.name for p in tmp_path.iterdir()) == before, "the dry run created a file"
    out = r.out
    assert "cases     8" in out and "4 grid points" in out, out
    assert "drive.gamma = [5.0, 7.0]" in out and "tube.dc = [30.0, 18.0]" in out, out
    assert "2 per grid point" in out and "MiB" in out, out
    cost = float(re.search(r"cost      ([0-9.e+]+) sub-particle steps", out).group(1))
    assert cost > 1e6, out
    assert "M sub-particle steps/s" in out and "one worker" in out, out


AXES_CAMPAIGN = """[campaign]
name = "axes"
scene = "{scene}"
replicas = 1
seed = 7

[set]
"run.periods" = 2.0
"run.transient_periods" = 0
"init.drag_time" = 5.0
"init.free_settle_time" = 2.0

[axes]
"grains.count" = [150, 200]
"contact.gamma" = [1.0, 2.0]
"""


def test_where_short_names_must_be_unambiguous(tmp_path):
    campaign = tmp_path / "axes.toml"
    campaign.write_text(AXES_CAMPAIGN.format(scene=SCENE))
    archive = tmp_path / "axes.h5"
    assert vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path).code == EXIT_DONE
    digest = sha256(archive)
    r = vibrobed("rerun", archive, "--where", "gamma==1", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT, r
    assert "'gamma' is ambiguous" in r.err and "drive.gamma" in r.err and "contact.gamma" in r.err, r
    assert sha256(archive) == digest, "a refused rerun changed the archive"
    # Full keys, and a short name that only one key ends in.
    r = vibrobed("rerun", archive, "--where", "contact.gamma==1 && count==150", cwd=tmp_path)
    assert r.code == EXIT_DONE and "1 of 4 cases to run" in r.err, r
    r = vibrobed("rerun", archive, "--where", "drive.gamma==1", cwd=tmp_path)
    assert r.code == EXIT_DONE and "no case matches" in r.err, r


def _modified(archive):
    with h5py.File(archive, "r") as f:
        return list(f["cases/modified"][()])


def _commands(archive):
    with h5py.File(archive, "r") as f:
        return [c.split(b"\0")[0].decode() for c in f["runs/command"][()]]


def test_rerun_set_run_control_key_changes_nothing_physical(reference, tmp_path):
    archive = tmp_path / "set.h5"
    shutil.copyfile(reference, archive)
    r = vibrobed("rerun", archive, "--case", 2, "--set", "run.wall_time_limit_s=600", cwd=tmp_path)
    assert r.code == EXIT_DONE, r
    assert _modified(archive) == [0] * 8
    assert any("--set run.wall_time_limit_s=600" in c for c in _commands(archive)), _commands(archive)
    got, want = read_group(archive, "cases"), read_group(reference, "cases")
    for name in want:
        if name not in TIMING_COLUMNS:
            assert same_bits(got[name], want[name]), name


def test_rerun_set_physics_key_needs_the_flag_and_marks_the_case(reference, tmp_path):
    archive = tmp_path / "physics.h5"
    shutil.copyfile(reference, archive)
    digest = sha256(archive)
    for bad, why in (("contact.k=700", "--allow-physics-change"), ("tube.dc=20", "axis"),
                     ("run.seed=3", "identity"), ("contact.kk=1", "contact.kk")):
        r = vibrobed("rerun", archive, "--case", 1, "--set", bad, cwd=tmp_path)
        assert r.code == EXIT_BAD_INPUT and why in r.err and len(r.vibrobed_lines()) == 1, (bad, r)
        assert sha256(archive) == digest, f"a refused --set {bad} changed the archive"
    r = vibrobed("rerun", archive, "--case", 1, "--set", "contact.k=700", "--allow-physics-change", cwd=tmp_path)
    assert r.code == EXIT_DONE, r
    assert _modified(archive) == [0, 1, 0, 0, 0, 0, 0, 0]
    assert any("--set contact.k=700 --allow-physics-change" in c for c in _commands(archive))
    with h5py.File(archive, "r") as f, h5py.File(reference, "r") as ref:
        assert f["cases/state_hash"][1] != ref["cases/state_hash"][1], "the override did not change the case"
        assert f["aggregates/flags"][0] & 32 and not f["aggregates/flags"][1] & 32
    s = status_json(archive, tmp_path)
    assert s["modified_cases"] == [1] and "modified" in s["aggregates"][0]["flags"], s
    st = vibrobed("status", archive, cwd=tmp_path)
    assert "1 case(s) modified" in st.out, st.out
    # Rerun without the override: the case is the campaign's own again.
    assert vibrobed("rerun", archive, "--case", 1, cwd=tmp_path).code == EXIT_DONE
    assert _modified(archive) == [0] * 8
    with h5py.File(archive, "r") as f, h5py.File(reference, "r") as ref:
        assert f["cases/state_hash"][1] == ref["cases/state_hash"][1]


def test_rerun_set_fixes_a_wall_time_failure(tmp_path):
    campaign = write_campaign(tmp_path, name="walltime", extra="""
[[override]]
where = { "drive.gamma" = 7.0, "tube.dc" = 18.0 }
set = { "run.wall_time_limit_s" = 0.001 }
""")
    archive = tmp_path / "walltime.h5"
    vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path)
    with h5py.File(archive, "r") as f:
        assert list(f["cases/status"][6:8]) == [FAILED, FAILED]
    assert vibrobed("rerun", archive, "--failed", cwd=tmp_path).code != EXIT_DONE  # fails the same way
    r = vibrobed("rerun", archive, "--failed", "--set", "run.wall_time_limit_s=0", cwd=tmp_path)
    # 0 means "no limit" for the scene; the campaign has none either.
    assert r.code == EXIT_DONE, r
    with h5py.File(archive, "r") as f:
        assert list(f["cases/status"][()]) == [DONE] * 8 and not np.any(f["cases/modified"][()])


ADAPTIVE_CAMPAIGN = """[campaign]
name = "adaptive"
scene = "{scene}"
seed = 3

[set]
"run.periods" = 2.0
"run.transient_periods" = 0
"init.drag_time" = 5.0
"init.free_settle_time" = 2.0

[adaptive]
target_sem_delta_z = 1e-9
min_replicas = 3
max_replicas = 4
batch = 1
"""


def test_status_shows_the_adaptive_decisions(tmp_path):
    campaign = tmp_path / "adaptive.toml"
    campaign.write_text(ADAPTIVE_CAMPAIGN.format(scene=SCENE))
    plan = vibrobed("sweep", campaign, "--dry-run", cwd=tmp_path)
    assert plan.code == EXIT_DONE and "adaptive: 3 per grid point first, then +1 per round up to 4" in plan.out, plan
    assert "cases     3 in the first round, at most 4" in plan.out, plan.out
    archive = tmp_path / "adaptive.h5"
    vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path)
    s = status_json(archive, tmp_path)
    assert s["adaptive"] and s["pending"] == 0 and s["reserved"] == 0 and s["done"] + s["failed"] == 4, s
    point = s["aggregates"][0]
    assert point["adaptive"]["decision"] == "max_replicas" and point["adaptive"]["requested"] == 4, point
    assert "target_missed" in point["flags"] and point["requested"] == 4, point
    st = vibrobed("status", archive, cwd=tmp_path)
    assert "max_replicas (round" in st.out and "T target_missed" in st.out, st.out
