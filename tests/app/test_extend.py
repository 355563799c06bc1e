"""vibrobed extend: a campaign grows by replicas and appended axis values without
recomputing what is there. Existing rows stay bitwise unchanged, the new ones
equal a fresh sweep of the grown campaign case for case (seeds come from the
parameter values and the replica), a kill -9 during extend loses nothing, and a
grown campaign that changes anything else is refused with the archive untouched."""

import shutil
import time

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (EXIT_BAD_INPUT, EXIT_DONE, Job, assert_same_results, case_rows_equal,
                                grid_campaign_text, mpi_args, result_columns, same_bits, sha256, sidecars, vibrobed,
                                wait_for_progress)

SMALL_CASES = 8


def write(directory, name, text):
    path = directory / f"{name}.toml"
    path.write_text(text)
    return path


def grown_text():
    # Three replicas instead of two, and Gamma = 6 appended to the Gamma axis.
    return grid_campaign_text("grow", 3).replace('"drive.gamma" = [5.0, 7.0]', '"drive.gamma" = [5.0, 7.0, 6.0]')


@pytest.fixture(scope="module")
def archives(tmp_path_factory):
    d = tmp_path_factory.mktemp("extend")
    small = write(d, "small", grid_campaign_text("grow", 2))
    grown = write(d, "grown", grown_text())
    original = d / "original.h5"
    r = vibrobed("sweep", small, "--out", original, cwd=d, ranks=3)
    assert r.code == EXIT_DONE, r
    extended = d / "extended.h5"
    shutil.copy(original, extended)
    r = vibrobed("extend", extended, grown, cwd=d, ranks=3)
    assert r.code == EXIT_DONE, r
    fresh = d / "fresh.h5"
    r = vibrobed("sweep", grown, "--out", fresh, cwd=d, ranks=3)
    assert r.code == EXIT_DONE, r
    return d, small, grown, original, extended, fresh


def keyed_rows(path):
    """{(grid params, replica): row index}"""
    with h5py.File(path, "r") as f:
        params = f["grid/params"][()]
        grid = f["cases/grid_index"][()]
        replica = f["cases/replica"][()]
    return {(tuple(params[g]), int(r)): c for c, (g, r) in enumerate(zip(grid, replica))}


def test_existing_rows_are_bitwise_unchanged(archives):
    _, _, _, original, extended, _ = archives
    with h5py.File(extended, "r") as f:
        assert f["cases/status"].shape == (18,)
        assert set(f["cases/status"][()]) == {2}
    assert case_rows_equal(extended, original, range(SMALL_CASES)) == []
    # The attempts and runs of the first sweep are kept, with the extend after them.
    with h5py.File(extended, "r") as f:
        kinds = [k.split(b"\0")[0].decode() for k in f["runs/kind"][()]]
    assert kinds == ["sweep", "extend"]


def test_new_rows_equal_a_fresh_sweep_of_the_grown_campaign(archives):
    _, _, _, _, extended, fresh = archives
    ext, new = keyed_rows(extended), keyed_rows(fresh)
    assert sorted(ext) == sorted(new)
    got, want = result_columns(extended), result_columns(fresh)
    for key, c in ext.items():
        for name in ("cases/seed", "cases/state_hash", "cases/delta_z", "cases/I", "cases/delta_z_mean"):
            assert same_bits(got[name][c], want[name][new[key]]), (name, key)
    # And so the aggregates of each grid point agree as well.
    with h5py.File(extended, "r") as f, h5py.File(fresh, "r") as g:
        np.testing.assert_array_equal(f["grid/params"][()], g["grid/params"][()])
        for name in ("delta_z_mean", "delta_z_sem", "I_mean", "done"):
            assert same_bits(f[f"aggregates/{name}"][()], g[f"aggregates/{name}"][()]), name


def test_kill_9_during_extend_then_resume(archives, tmp_path):
    d, _, grown, original, extended, _ = archives
    archive = tmp_path / "killed.h5"
    shutil.copy(original, archive)
    job = Job(mpi_args(3, "extend", archive, grown), cwd=tmp_path)
    # Until a new case is done: the grown archive has replaced the old one.
    wait_for_progress(job, archive, tmp_path, min_done=SMALL_CASES + 1)
    job.kill()
    r = vibrobed("resume", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, extended)


def test_kill_9_before_the_rename_leaves_the_old_archive(archives, tmp_path):
    _, _, grown, original, extended, _ = archives
    archive = tmp_path / "early.h5"
    shutil.copy(original, archive)
    gate = tmp_path / "gate"
    job = Job(mpi_args(3, "extend", archive, grown), cwd=tmp_path,
              env={"VIBROBED_TEST_PAUSE": f"extend={gate}"})
    partial = tmp_path / "early.h5.extend.partial"
    for _ in range(1200):  # the grown archive is being written beside the old one
        if partial.exists():
            break
        assert job.process.poll() is None, job.wait()
        time.sleep(0.1)
    time.sleep(1.0)  # copying, or held at the pause before the rename: either way before it
    job.kill()
    assert sha256(archive) == sha256(original)
    # Extending again starts over from the old archive and gives the same result.
    r = vibrobed("extend", archive, grown, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, extended)
    assert not partial.exists()


@pytest.mark.parametrize("change, key", [
    ('"run.periods" = 4.0', "run.periods"),
    ("seed = 20260101", "campaign.seed"),
    ('"drive.gamma" = [5.0, 7.0]', "axes.drive.gamma"),
])
def test_extend_that_changes_anything_else_is_refused(change, key, archives, tmp_path):
    _, _, _, original, _, _ = archives
    replacement = {'"run.periods" = 4.0': '"run.periods" = 5.0', "seed = 20260101": "seed = 7",
                   '"drive.gamma" = [5.0, 7.0]': '"drive.gamma" = [7.0, 5.0, 6.0]'}[change]
    bad = write(tmp_path, "bad", grown_text().replace(
        '"drive.gamma" = [5.0, 7.0, 6.0]', '"drive.gamma" = [5.0, 7.0]').replace(change, replacement))
    archive = tmp_path / "target.h5"
    shutil.copy(original, archive)
    before = sha256(archive), archive.stat().st_mtime_ns
    r = vibrobed("extend", archive, bad, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and "bad.toml:" in lines[0] and key in lines[0], r
    assert (sha256(archive), archive.stat().st_mtime_ns) == before
    assert sidecars(archive) == [] and not (tmp_path / "target.h5.extend.partial").exists()
