"""Wrong files and wrong targets are refused with exit code 2 and a clear message,
leaving every file as it was; a second run on an archive in use is refused."""

import fcntl
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (EXIT_BAD_INPUT, EXIT_DONE, Job, assert_same_results, mpi_args, sha256, status_json,
                                vibrobed, write_campaign)


def make_text(path, reference):
    path.write_text("# not an archive\ncases = 8\n")


def make_truncated(path, reference):
    data = Path(reference).read_bytes()
    path.write_bytes(data[: len(data) // 2])


def make_foreign_hdf5(path, reference):
    with h5py.File(path, "w") as f:
        f["cases/status"] = np.zeros(8, dtype=np.int32)
        f.attrs["cases"] = 8


def make_other_format(path, reference):
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(8.0)
        f.attrs["format"] = "some-other-format"


def make_newer_schema(path, reference):
    shutil.copyfile(reference, path)
    with h5py.File(path, "r+") as f:
        f.attrs["schema_version"] = np.int64(99)


KINDS = {
    "text": (make_text, "as an HDF5 archive"),
    "truncated": (make_truncated, "as an HDF5 archive"),
    "foreign-hdf5": (make_foreign_hdf5, "not a vibrobed archive"),
    "other-format": (make_other_format, "not a vibrobed archive"),
    "newer-schema": (make_newer_schema, "schema version 99, newer than this vibrobed"),
    "missing": (None, "does not exist"),
}
COMMANDS = {
    "resume": (["resume"], 2),
    "rerun": (["rerun", "--failed"], 2),
    "rerun-case": (["rerun", "--case", "0"], 2),
    "status": (["status"], None),
}


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("kind", list(KINDS))
def test_wrong_file_is_refused_and_untouched(kind, command, reference, tmp_path):
    make, message = KINDS[kind]
    path = tmp_path / f"{kind}.h5"
    if make:
        make(path, reference)
        digest = sha256(path)
    args, ranks = COMMANDS[command]
    r = vibrobed(*args, path, cwd=tmp_path, ranks=ranks)
    assert r.code == EXIT_BAD_INPUT, r
    if kind == "missing" and command == "status":
        message = "as an HDF5 archive (missing"
    assert message in r.err and str(path) in r.err, r
    if make:
        assert sha256(path) == digest, f"{command} modified the {kind} file"
    else:
        assert not path.exists(), f"{command} created the missing archive"
    assert not Path(str(path) + ".partial").exists()


def test_sweep_onto_an_existing_archive_is_refused(reference, campaign, tmp_path):
    archive = tmp_path / "existing.h5"
    shutil.copyfile(reference, archive)
    digest = sha256(archive)
    r = vibrobed("sweep", campaign, "--out", archive, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert "already exists" in r.err and "vibrobed resume" in r.err, r
    assert sha256(archive) == digest


def test_sweep_onto_an_existing_foreign_file_is_refused(campaign, tmp_path):
    target = tmp_path / "notes.h5"
    target.write_text("precious notes\n")
    r = vibrobed("sweep", campaign, "--out", target, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert target.read_text() == "precious notes\n"


def assert_refused_before_any_work(r, directory):
    assert r.code == EXIT_BAD_INPUT, r
    assert "sweep of" not in r.err and "done," not in r.err, f"work started: {r}"
    assert str(directory) in r.err, r


def test_sweep_into_a_missing_directory_fails_before_any_work(campaign, tmp_path):
    directory = tmp_path / "no" / "such" / "dir"
    r = vibrobed("sweep", campaign, "--out", directory / "out.h5", cwd=tmp_path, ranks=2)
    assert_refused_before_any_work(r, directory)
    assert "does not exist" in r.err, r
    assert not (tmp_path / "no").exists()


def test_sweep_into_a_file_as_directory_fails_before_any_work(campaign, tmp_path):
    not_a_dir = tmp_path / "plain_file"
    not_a_dir.write_text("x")
    r = vibrobed("sweep", campaign, "--out", not_a_dir / "out.h5", cwd=tmp_path, ranks=2)
    assert_refused_before_any_work(r, not_a_dir)
    assert not_a_dir.read_text() == "x"


def test_sweep_into_an_unwritable_directory_fails_before_any_work():
    # Root may write anywhere, so as root the sweep runs as 'nobody' (setpriv) in a
    # world-readable scratch directory outside pytest's private tmp_path.
    prefix = []
    if os.geteuid() == 0:
        if not shutil.which("setpriv"):
            pytest.skip("running as root without setpriv: cannot make a directory unwritable")
        prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
    scratch = Path(tempfile.mkdtemp(prefix="vibrobed_ro_"))
    try:
        scratch.chmod(0o755)
        campaign = write_campaign(scratch)
        campaign.chmod(0o644)
        readonly = scratch / "readonly"
        readonly.mkdir()
        readonly.chmod(0o555)
        env = dict(os.environ, HOME=str(scratch), TMPDIR="/tmp")
        args = prefix + mpi_args(2, "sweep", campaign, "--out", readonly / "out.h5")
        started = time.monotonic()
        p = subprocess.run(args, cwd=scratch, env=env, capture_output=True, text=True, timeout=120)
        assert p.returncode == EXIT_BAD_INPUT, (p.returncode, p.stdout, p.stderr)
        assert "not writable" in p.stderr and str(readonly) in p.stderr, p.stderr
        assert "sweep of" not in p.stderr, p.stderr
        assert list(readonly.iterdir()) == []
        assert time.monotonic() - started < 60
    finally:
        (scratch / "readonly").chmod(0o755)
        shutil.rmtree(scratch, ignore_errors=True)


def test_two_concurrent_sweeps_on_one_archive(campaign, tmp_path, reference):
    archive = tmp_path / "contended.h5"
    first = Job(mpi_args(3, "sweep", campaign, "--out", archive), cwd=tmp_path)
    second = Job(mpi_args(3, "sweep", campaign, "--out", archive), cwd=tmp_path)
    r1, r2 = first.wait(), second.wait()
    codes = sorted([r1.code, r2.code])
    assert codes == [EXIT_DONE, EXIT_BAD_INPUT], (r1, r2)
    loser = r1 if r1.code == EXIT_BAD_INPUT else r2
    assert "in use by another vibrobed run" in loser.err or "already exists" in loser.err, loser
    assert_same_results(archive, reference)


def test_second_sweep_while_the_first_runs_is_refused(campaign, tmp_path, reference):
    """The lock proper: the archive does not exist yet, but another run holds its lock."""
    archive = tmp_path / "locked.h5"
    # The first sweep holds at its finalise point (lock still held) until the gate
    # file exists, so it cannot finish before the refused commands have run.
    gate = tmp_path / "finalise.gate"
    first = Job(mpi_args(3, "sweep", campaign, "--out", archive), cwd=tmp_path,
                env={"VIBROBED_TEST_PAUSE": f"finalise={gate}"})
    # Wait until the first sweep is running cases (it holds the lock for its whole run).
    deadline = time.monotonic() + 120
    while True:
        s = status_json(archive, tmp_path)
        if s is not None and s["running"] + s["done"] >= 1:
            break
        assert time.monotonic() < deadline and first.process.poll() is None, first.wait()
        time.sleep(0.05)
    for args in (["resume", archive], ["rerun", archive, "--case", "0"]):
        r = vibrobed(*args, cwd=tmp_path, ranks=2)
        assert r.code == EXIT_BAD_INPUT, r
        assert "in use by another vibrobed run" in r.err, r
    # A sweep finds the archive existing before it gets to the lock, so the lock
    # of a sweep is exercised on a fresh path whose lock another process holds.
    other = tmp_path / "other.h5"
    with open(str(other) + ".lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        r = vibrobed("sweep", campaign, "--out", other, cwd=tmp_path, ranks=2)
        assert r.code == EXIT_BAD_INPUT, r
        assert "in use by another vibrobed run" in r.err, r
        assert not other.exists()
    assert first.process.poll() is None, "the first sweep ended while it should hold at its gate"
    gate.touch()
    r = first.wait()
    assert r.code == EXIT_DONE, r
    assert_same_results(archive, reference)


def test_resume_of_an_archive_whose_creation_was_interrupted(reference, tmp_path):
    """A sweep killed while creating its archive leaves only NAME.partial: resume says so."""
    archive = tmp_path / "never.h5"
    partial = tmp_path / "never.h5.partial"
    shutil.copyfile(reference, partial)
    digest = sha256(partial)
    r = vibrobed("resume", archive, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert "never completed" in r.err and "run the sweep again" in r.err, r
    assert sha256(partial) == digest and not archive.exists()
