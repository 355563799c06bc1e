"""The results of a campaign do not depend on how many MPI ranks ran it."""

import h5py
import pytest

from vibrobed_app_tests import (CASES, DONE, EXIT_DONE, assert_same_results, case_status, runs_table, used_attempts,
                      vibrobed)


# 1 rank: rank 0 runs every case itself; 2: a master and one worker; 3: a master and two workers.
# None: no mpirun at all (an MPI singleton).
@pytest.mark.parametrize("ranks", [1, 2, None], ids=["mpirun-n1", "mpirun-n2", "singleton"])
def test_results_do_not_depend_on_the_rank_count(ranks, campaign, tmp_path, reference):
    archive = tmp_path / "out.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path, ranks=ranks)
    assert r.code == EXIT_DONE, r
    status, reasons = case_status(archive)
    assert list(status) == [DONE] * CASES, reasons
    assert_same_results(archive, reference)  # the reference ran with mpirun -n 3

    ids, outcomes, run_rows, _ = used_attempts(archive)
    assert sorted(ids) == list(range(CASES))
    assert list(outcomes) == [DONE] * CASES
    assert set(run_rows) == {0}
    kinds, codes, _ = runs_table(archive)
    assert kinds == ["sweep"] and list(codes) == [EXIT_DONE]
    with h5py.File(archive, "r") as f:
        assert f["runs/ranks"][0] == (ranks or 1)
        workers = set(f["cases/worker_rank"][()])
    # With workers, the master (rank 0) runs no case.
    assert workers == ({0} if ranks in (1, None) else {1})


def test_reference_used_both_workers(reference):
    with h5py.File(reference, "r") as f:
        assert set(f["cases/worker_rank"][()]) == {1, 2}
        assert f["runs/ranks"][0] == 3
