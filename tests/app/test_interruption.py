"""A campaign killed (kill -9) or stopped (SIGUSR1) mid-way is resumed to the same results."""

import signal
from collections import Counter

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (CASES, DONE, EXIT_DONE, EXIT_RESUMABLE, INTERRUPTED, PENDING, RUNNING, Job,
                      assert_same_results, case_status, mpi_args, runs_table, status_json, used_attempts, vibrobed,
                      wait_for_progress)


def assert_each_case_done_once(archive):
    ids, outcomes, _, reasons = used_attempts(archive)
    done = Counter(int(c) for c, o in zip(ids, outcomes) if o == DONE)
    assert done == Counter(range(CASES)), f"done attempts per case: {dict(done)}"
    # Every other attempt was cut short: none is left 'running', none superseded (nothing was rerun).
    others = sorted({int(o) for o in outcomes if o != DONE})
    assert others in ([], [INTERRUPTED]), f"attempt outcomes {list(outcomes)}"
    return ids, outcomes, reasons


def test_kill_9_mid_campaign_then_resume(campaign, tmp_path, reference):
    archive = tmp_path / "killed.h5"
    job = Job(mpi_args(3, "sweep", campaign, "--out", archive), cwd=tmp_path)
    at_kill = wait_for_progress(job, archive, tmp_path, min_done=2)
    job.kill()  # SIGKILL to mpirun and to every rank at the same moment
    assert job.process.returncode == -signal.SIGKILL

    # The archive survives with the cases committed before the kill.
    s = status_json(archive, tmp_path)
    assert s is not None, "vibrobed status cannot read the archive of a killed job"
    assert s["done"] >= at_kill["done"] and s["done"] < CASES
    assert not s["complete"]
    status, _ = case_status(archive)
    assert set(status) <= {PENDING, RUNNING, DONE}
    kinds, codes, end_times = runs_table(archive)
    assert kinds == ["sweep"] and list(codes) == [-1] and np.isnan(end_times[0])  # it never ended

    r = vibrobed("resume", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert f"{CASES - s['done']} of {CASES} cases to run" in r.err, r
    assert_same_results(archive, reference)

    ids, outcomes, reasons = assert_each_case_done_once(archive)
    # The attempts that were running when the job died are marked interrupted.
    was_running = [c for c, st in enumerate(status) if st == RUNNING]
    interrupted = [int(c) for c, o in zip(ids, outcomes) if o == INTERRUPTED]
    assert sorted(interrupted) == sorted(was_running)
    assert all("interrupted" in reasons[k] for k, o in enumerate(outcomes) if o == INTERRUPTED)
    kinds, codes, end_times = runs_table(archive)
    assert kinds == ["sweep", "resume"]
    assert list(codes) == [-1, EXIT_DONE]
    s = status_json(archive, tmp_path)
    assert s["complete"] and s["done"] == CASES


@pytest.mark.parametrize("target", ["whole-job", "mpirun-only"])
def test_sigusr1_stops_resumably_then_resume(target, campaign, tmp_path, reference):
    archive = tmp_path / "stopped.h5"
    job = Job(mpi_args(3, "sweep", campaign, "--out", archive, "--grace", "0"), cwd=tmp_path)
    wait_for_progress(job, archive, tmp_path, min_done=2)
    if target == "whole-job":
        job.signal_all(signal.SIGUSR1)  # os.killpg on mpirun's and every rank's process group
    else:
        job.signal_mpirun(signal.SIGUSR1)  # mpirun forwards it to the ranks
    r = job.wait()
    assert r.code == EXIT_RESUMABLE, r
    assert f"vibrobed resume {archive}" in r.err, r

    # Closed cleanly: the run row is complete, no case is left 'running', the interrupted ones are pending again.
    kinds, codes, end_times = runs_table(archive)
    assert kinds == ["sweep"] and list(codes) == [EXIT_RESUMABLE] and np.isfinite(end_times[0])
    status, reasons = case_status(archive)
    assert RUNNING not in status
    assert PENDING in status and DONE in status
    ids, outcomes, _, attempt_reasons = used_attempts(archive)
    assert RUNNING not in outcomes
    for k, outcome in enumerate(outcomes):
        if outcome == INTERRUPTED:
            assert status[ids[k]] == PENDING and reasons[ids[k]].startswith("interrupted"), (ids[k], reasons[ids[k]])
    with h5py.File(archive, "r") as f:  # h5py opens it: a valid, closed HDF5 file
        assert f.attrs["format"] == b"vibrobed-archive"

    st = vibrobed("status", archive, cwd=tmp_path)
    assert st.code == 0, st
    assert "incomplete" in st.out, st
    s = status_json(archive, tmp_path)
    assert not s["complete"] and s["pending"] >= 1 and s["running"] == 0

    r = vibrobed("resume", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, reference)
    assert_each_case_done_once(archive)
    kinds, codes, _ = runs_table(archive)
    assert kinds == ["sweep", "resume"] and list(codes) == [EXIT_RESUMABLE, EXIT_DONE]
    assert status_json(archive, tmp_path)["complete"]
