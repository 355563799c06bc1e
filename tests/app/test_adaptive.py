"""Adaptive replicas ([adaptive], docs/STATISTICS.md §3): decisions from completed
cases only, so the same campaign gives the same cases and bitwise-equal results
for any rank count, after a kill -9 and resume too; an unreachable target stops
at max_replicas and says so."""

import time

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (EXIT_DONE, Job, assert_same_results, grid_campaign_text, mpi_args, read_group,
                                same_bits, status_json, vibrobed)

RESERVED = 4
TARGET_MISSED = 8  # aggregates/flags bit
MAX_REPLICAS = 5


def write_adaptive(directory, name, target):
    text = grid_campaign_text(name, None, extra=f"""
[adaptive]
target_sem_delta_z = {target}
min_replicas = 2
max_replicas = {MAX_REPLICAS}
batch = 2
""")
    path = directory / f"{name}.toml"
    path.write_text(text)
    return path


def adaptive_columns(path):
    return read_group(path, "adaptive")


@pytest.fixture(scope="module")
def adaptive_reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("adaptive")
    # A target no 4-period run reaches with 2 replicas but some reach with more.
    campaign = write_adaptive(d, "adaptive", 0.6)
    archive = d / "reference.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=d, ranks=3)
    assert r.code == EXIT_DONE, r
    return campaign, archive, r


def test_adaptive_rounds_are_recorded(adaptive_reference):
    _, archive, run = adaptive_reference
    assert "adaptive round 0:" in run.err, run
    a = adaptive_columns(archive)
    decided = a["decision"][:, 0] >= 0
    assert decided[0], "round 0 was not recorded"
    with h5py.File(archive, "r") as f:
        status = f["cases/status"][()]
        grid = f["cases/grid_index"][()]
        replica = f["cases/replica"][()]
        requested = f["aggregates/requested"][()]
    last = a["requested"][np.flatnonzero(decided)[-1]]
    for g in range(4):
        rows = grid == g
        # Exactly the requested replicas ran; the rest stay reserved, lowest replicas first.
        ran = replica[rows][status[rows] != RESERVED]
        assert sorted(ran) == list(range(last[g])), (g, ran, last[g])
        assert requested[g] == last[g]
    assert set(np.unique(status)) <= {2, 3, RESERVED}


@pytest.mark.parametrize("ranks", [None, 2])
def test_adaptive_results_do_not_depend_on_the_rank_count(ranks, adaptive_reference, tmp_path):
    campaign, reference, _ = adaptive_reference
    archive = tmp_path / f"ranks{ranks}.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path, ranks=ranks)
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, reference)
    got, want = adaptive_columns(archive), adaptive_columns(reference)
    assert sorted(got) == sorted(want)
    for k in want:
        assert same_bits(got[k], want[k]), k


def test_kill_9_during_adaptive_rounds_then_resume(adaptive_reference, tmp_path):
    campaign, reference, _ = adaptive_reference
    archive = tmp_path / "killed.h5"
    job = Job(mpi_args(3, "sweep", campaign, "--out", archive), cwd=tmp_path)
    # Kill once the first decision is taken, while the requested replicas run.
    for _ in range(1200):
        if job.seen("adaptive round 0:") or job.process.poll() is not None:
            break
        time.sleep(0.1)
    job.kill()
    r = vibrobed("resume", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, reference)
    got, want = adaptive_columns(archive), adaptive_columns(reference)
    for k in want:
        assert same_bits(got[k], want[k]), k


def test_unreachable_target_stops_at_max_replicas_and_says_so(tmp_path):
    campaign = write_adaptive(tmp_path, "unreachable", 1e-9)
    archive = tmp_path / "unreachable.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert f"stopped at max_replicas {MAX_REPLICAS} above the target" in r.err, r
    with h5py.File(archive, "r") as f:
        assert list(f["aggregates/requested"][()]) == [MAX_REPLICAS] * 4
        assert all(flag & TARGET_MISSED for flag in f["aggregates/flags"][()])
        assert not np.any(f["cases/status"][()] == RESERVED)
    s = status_json(archive, tmp_path)
    assert s is not None and s["complete"]
