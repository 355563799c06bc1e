"""resume, rerun and status on broken archives, and sweeps onto bad targets.

- Truncated, damaged in the superblock or the metadata the runner relies on,
  of a newer schema, foreign: a clear one-line error, exit code 2, the file
  byte-identical afterwards (sha256), no .lock or .partial left beside it.
- Damaged in raw data or in bytes HDF5 does not need (the middle of the file is
  raw data here, and so are most random offsets): such a file may legitimately
  still open. The command must then either work (and leave a readable archive)
  or fail clearly (exit 1 or 2 with a vibrobed message); never crash or hang.
- Another campaign's archive under a campaign's output path: the sweep refuses.
- A full disk at the start, and an unwritable directory: a clear error before
  any work, nothing created. A disk that fills up during a sweep does not stop
  it (every byte of the archive is allocated when it is created)."""

import os
import random
import shutil
import struct
import subprocess
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

import reliability_helpers as rh

# ---------------------------------------------------------------- damaging a copy of the reference archive


def dataset_region(archive, name):
    """(byte offset, size) of a dataset's data in the file (its first chunk if chunked)."""
    with h5py.File(archive, "r") as f:
        ds = f[name]
        offset = ds.id.get_offset()
        if offset is None:
            info = ds.id.get_chunk_info(0)
            return info.byte_offset, info.size
        return offset, ds.id.get_storage_size()


def raw_regions(archive):
    regions = []
    with h5py.File(archive, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                offset = obj.id.get_offset()
                if offset is not None:
                    regions.append((offset, offset + obj.id.get_storage_size()))
                else:
                    for k in range(obj.id.get_num_chunks()):
                        info = obj.id.get_chunk_info(k)
                        regions.append((info.byte_offset, info.byte_offset + info.size))
        f.visititems(visit)
    return sorted(regions)


def metadata_regions(archive):
    """Byte ranges that hold no dataset's data: superblock, object headers, B-trees, heaps, free space."""
    size, regions, pos = Path(archive).stat().st_size, [], 0
    for start, end in raw_regions(archive):
        if start > pos:
            regions.append((pos, start))
        pos = max(pos, end)
    if pos < size:
        regions.append((pos, size))
    return regions


def chunk_key_offset(data, archive, name):
    """Where the chunk B-tree of a 1-D chunked dataset keeps its first chunk's coordinate."""
    address, size = dataset_region(archive, name)
    at = data.find(b"TREE")
    while at >= 0:
        # v1 B-tree node: "TREE", type, level, entries, 2 sibling addresses; then key 0 (chunk size,
        # filter mask, 2 coordinates of 8 bytes for a 1-D dataset), then child 0 (the chunk's address).
        node_type, level = data[at + 4], data[at + 5]
        if node_type == 1 and level == 0:
            chunk_size, = struct.unpack_from("<I", data, at + 24)
            child, = struct.unpack_from("<Q", data, at + 48)
            if child == address and chunk_size == size:
                return at + 32
        at = data.find(b"TREE", at + 4)
    raise AssertionError(f"no chunk B-tree node found for {name}")


def flip(data, offset, count, mask=0xFF):
    b = bytearray(data)
    for k in range(count):
        b[offset + k] ^= mask
    return bytes(b)


def flip_dataset(data, archive, name, count=48):
    offset, size = dataset_region(archive, name)
    return flip(data, offset, min(count, size), 0x5A)


def newer_schema(path, reference):
    shutil.copyfile(reference, path)
    with h5py.File(path, "r+") as f:
        f.attrs["schema_version"] = np.int64(99)


def foreign_hdf5(path, reference):
    with h5py.File(path, "w") as f:
        f["cases/status"] = np.zeros(12, dtype=np.int32)
        f.attrs["format"] = "vibrobed-archive-not"


# Each maker: (data of the reference, its path) -> damaged bytes.
STRICT = {  # must be refused: exit 2, untouched
    "truncated-half": lambda d, a: d[: len(d) // 2],
    "truncated-to-superblock": lambda d, a: d[:96],
    "truncated-by-one-byte": lambda d, a: d[:-1],
    "empty": lambda d, a: b"",
    "superblock-signature": lambda d, a: flip(d, 0, 4),
    "superblock-versions": lambda d, a: flip(d, 8, 3),
    "superblock-sizes": lambda d, a: flip(d, 13, 2),
    "superblock-base-address": lambda d, a: flip(d, 24, 4),
    "superblock-eof-address": lambda d, a: flip(d, 40, 3),
    "superblock-root-address": lambda d, a: flip(d, 64, 4),
    # Raw data that the runner uses as indices or codes: found out of range when the file is opened.
    "status-out-of-range": lambda d, a: flip_dataset(d, a, "cases/status"),
    "grid-index-out-of-range": lambda d, a: flip_dataset(d, a, "cases/grid_index"),
    "attempt-case-out-of-range": lambda d, a: flip_dataset(d, a, "attempts/case_id"),
    # A chunk that its index no longer finds: one rank would allocate it anew, the others would hang.
    "chunk-index-key": lambda d, a: flip(d, chunk_key_offset(d, a, "runs/end_time"), 4, 0x2B),
}
STRICT_FILES = {"newer-schema": (newer_schema, "schema version 99, newer than this vibrobed"),
                "foreign-hdf5": (foreign_hdf5, "not a vibrobed archive")}
LENIENT = {  # may still open: work, or fail clearly
    "middle-of-file": lambda d, a: flip(d, len(d) // 2, 64, 0xA5),
    "raw-delta-z": lambda d, a: flip_dataset(d, a, "cases/delta_z_mean", 96),
    "raw-flow": lambda d, a: flip_dataset(d, a, "cases/flow_jx", 400),
    "raw-attempt-reasons": lambda d, a: flip_dataset(d, a, "attempts/reason", 300),
    "superblock-scratch-pad": lambda d, a: flip(d, 80, 16),
}
METADATA_SEED = int(os.environ.get("VIBROBED_CORRUPTION_SEED", "20261215"))
METADATA_FLIPS = 6

COMMANDS = {  # name: (arguments before and after the archive, ranks)
    "status": (["status"], [], None),
    "resume": (["resume"], [], 2),
    "rerun": (["rerun"], ["--case", "0"], 2),
}
# A refusal happens on rank 0 before any collective step, the same for resume and
# rerun, and the same for every kind of damage: so most refusals run as MPI
# singletons (mpirun costs 2 s a start on 2 loaded cores); resume of these kinds
# also runs under mpirun -n 2.
UNDER_MPIRUN = {"truncated-half", "superblock-root-address", "status-out-of-range", "attempt-case-out-of-range",
                "chunk-index-key", "newer-schema", "foreign-hdf5"}


def refusal_ranks(kind, command):
    return 2 if command == "resume" and kind in UNDER_MPIRUN else None


def run_on(command, path, cwd, ranks="default"):
    before, after, default_ranks = COMMANDS[command]
    ranks = default_ranks if ranks == "default" else ranks
    return rh.vibrobed(*before, path, *after, cwd=cwd, ranks=ranks, timeout=120)


def crashed(r):
    """A rank died of a signal (the singleton's own code is negative; mpirun reports it)."""
    return (r.code < 0 or r.code >= 128 or "exited on signal" in r.err or "Segmentation fault" in r.err
            or "Signal: " in r.err or "Aborted" in r.err)


def assert_refused(r, path, digest, message=None):
    assert not crashed(r), f"crashed: {r}"
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and str(path) in lines[0], f"want one vibrobed line naming {path}: {r}"
    if message:
        assert message in lines[0], r
    assert rh.sha256(path) == digest, f"{r.args}: the refused file was modified"
    assert not rh.sidecars(path), f"left beside {path}: {rh.sidecars(path)}"


@pytest.fixture(scope="module")
def reference_bytes(reference):
    return Path(reference).read_bytes()


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("kind", list(STRICT))
def test_damaged_archive_is_refused_untouched(kind, command, reference, reference_bytes, tmp_path):
    path = tmp_path / f"{kind}.h5"
    path.write_bytes(STRICT[kind](reference_bytes, reference))
    digest = rh.sha256(path)
    r = run_on(command, path, tmp_path, refusal_ranks(kind, command))
    assert_refused(r, path, digest)


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("kind", list(STRICT_FILES))
def test_newer_or_foreign_archive_is_refused_untouched(kind, command, reference, tmp_path):
    make, message = STRICT_FILES[kind]
    path = tmp_path / f"{kind}.h5"
    make(path, reference)
    digest = rh.sha256(path)
    r = run_on(command, path, tmp_path, refusal_ranks(kind, command))
    assert_refused(r, path, digest, message)


def check_lenient(r, path, digest, cwd):
    assert not crashed(r), f"crashed: {r}"
    if r.code == rh.EXIT_DONE:
        s = rh.status_json(path, cwd)  # what worked left a readable archive
        assert s is not None, f"{r.args} succeeded but left an unreadable archive"
        return "worked"
    assert r.code in (rh.EXIT_BAD_INPUT, rh.EXIT_INTERNAL), r
    assert r.vibrobed_lines(), f"failed without a message: {r}"
    if r.code == rh.EXIT_BAD_INPUT:
        assert rh.sha256(path) == digest, f"{r.args}: refused (exit 2) but modified the file"
    return f"failed: {r.vibrobed_lines()[-1]}"


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("kind", list(LENIENT))
def test_raw_data_damage_works_or_fails_clearly(kind, command, reference, reference_bytes, tmp_path):
    path = tmp_path / f"{kind}.h5"
    path.write_bytes(LENIENT[kind](reference_bytes, reference))
    outcome = check_lenient(run_on(command, path, tmp_path), path, rh.sha256(path), tmp_path)
    print(f"{kind} {command}: {outcome}")


def test_random_metadata_damage_works_or_fails_clearly(reference, reference_bytes, tmp_path):
    """Bytes flipped at seeded random places outside every dataset's data (object headers, B-trees, heaps)."""
    rng = random.Random(METADATA_SEED)
    regions = metadata_regions(reference)
    total = sum(end - start for start, end in regions)
    print(f"metadata corruption seed {METADATA_SEED} (VIBROBED_CORRUPTION_SEED), {total} metadata bytes")
    for k in range(METADATA_FLIPS):
        x = rng.randrange(total)
        for start, end in regions:
            if x < end - start:
                offset = start + x
                break
            x -= end - start
        width = min(rng.choice([1, 2, 4, 8]), len(reference_bytes) - offset)
        path = tmp_path / f"meta{k}.h5"
        mask = rng.randrange(1, 256)
        for command in COMMANDS:
            path.write_bytes(flip(reference_bytes, offset, width, mask))
            for p in rh.sidecars(path):
                p.unlink()
            ranks = None if command == "rerun" else "default"  # resume covers the multi-rank path
            outcome = check_lenient(run_on(command, path, tmp_path, ranks), path, rh.sha256(path), tmp_path)
            print(f"  offset {offset} ({width} bytes) {command}: {outcome}")


def test_resume_of_a_damaged_archive_leaves_no_lock_and_a_sound_copy_resumes(reference, reference_bytes, tmp_path):
    """The refusal is about the file: the same archive undamaged resumes (nothing to do) with exit 0."""
    good = tmp_path / "good.h5"
    good.write_bytes(reference_bytes)
    r = rh.vibrobed("resume", good, cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE and "0 of 12 cases to run" in r.err, r
    rh.assert_same_results(good, reference)


# ---------------------------------------------------------------- another campaign's archive

def test_another_campaigns_archive_at_the_output_path_is_refused(reference, tmp_path):
    """A valid archive of campaign A renamed over campaign B's output path: `sweep B` refuses."""
    campaign_b = rh.write_campaign(tmp_path, name="campaign_b", output="b.h5")
    target = tmp_path / "b.h5"
    shutil.copyfile(reference, tmp_path / "a.h5")
    os.rename(tmp_path / "a.h5", target)
    digest = rh.sha256(target)
    for ranks in (None, 2):
        r = rh.vibrobed("sweep", campaign_b, cwd=tmp_path, ranks=ranks)
        assert not crashed(r), r
        assert r.code == rh.EXIT_BAD_INPUT, r
        assert "already exists" in r.err and "b.h5" in r.err and "sweep of" not in r.err, r
        assert rh.sha256(target) == digest
        assert not rh.sidecars(target), rh.sidecars(target)
    with h5py.File(target, "r") as f:
        assert f.attrs["campaign_name"] == b"chaos"  # still A's


# ---------------------------------------------------------------- full disk, unwritable directory

class Tmpfs:
    def __init__(self, directory, size):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(self.directory)],
                           capture_output=True, text=True)
        if p.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs (needs root or CAP_SYS_ADMIN): {p.stderr.strip()}")

    def close(self):
        for flags in ([], ["-l"]):
            if subprocess.run(["umount", *flags, str(self.directory)], capture_output=True).returncode == 0:
                return


@pytest.fixture
def small_disk(tmp_path):
    disk = Tmpfs(tmp_path / "small", "200k")
    yield disk.directory
    disk.close()


@pytest.mark.parametrize("ranks", [None, 2])
def test_sweep_onto_a_full_disk_is_refused_before_any_work(ranks, small_disk, tmp_path):
    quick = rh.SOURCE_DIR / "campaigns" / "quick.toml"
    started = time.monotonic()
    r = rh.vibrobed("sweep", quick, "--out", small_disk / "quick.h5", cwd=tmp_path, ranks=ranks, timeout=120)
    assert not crashed(r), r
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and "not enough free space" in lines[0] and str(small_disk) in lines[0], r
    assert "sweep of" not in r.err and "done," not in r.err, f"work started: {r}"
    assert list(small_disk.iterdir()) == [], list(small_disk.iterdir())
    assert time.monotonic() - started < 60


def test_run_onto_a_full_disk_is_refused_before_any_work(small_disk, tmp_path):
    r = rh.vibrobed("run", rh.SCENE, "--out", small_disk / "one.h5", cwd=tmp_path, timeout=120)
    assert not crashed(r), r
    assert r.code == rh.EXIT_BAD_INPUT, r
    assert "not enough free space" in r.err and "settle" not in r.err, f"the case ran: {r}"
    assert list(small_disk.iterdir()) == []


def fill(directory):
    with open(Path(directory) / "filler", "wb") as f:
        try:
            while True:
                f.write(b"\0" * (1 << 16))
        except OSError:
            pass


def test_disk_filling_up_during_a_sweep_loses_nothing(reference, chaos_campaign, tmp_path):
    """Every byte of the archive is allocated when it is created: a disk full later does not stop the sweep."""
    disk = Tmpfs(tmp_path / "disk", "4m")
    try:
        archive = disk.directory / "filling.h5"
        job = rh.Job(rh.mpi_args(3, "sweep", chaos_campaign, "--out", archive), cwd=tmp_path)
        deadline = time.monotonic() + 120
        while not archive.exists():
            assert job.process.poll() is None and time.monotonic() < deadline, job.wait()
            time.sleep(0.02)
        fill(disk.directory)
        assert os.statvfs(disk.directory).f_bavail == 0
        r = job.wait()
        assert r.code == rh.EXIT_DONE, r
        rh.assert_same_results(archive, reference)
    finally:
        disk.close()


def test_full_disk_when_a_rerun_needs_more_rows_aborts_the_job_clearly(reference, tmp_path):
    """A rerun that must grow the attempts table past its first chunk on a full disk: the flush fails on one
    rank. The job ends at once (exit 1, one line naming the error) instead of the other ranks waiting forever;
    once there is room, resume completes the campaign with the reference's results."""
    disk = Tmpfs(tmp_path / "disk", "2m")
    try:
        archive = disk.directory / "grown.h5"
        shutil.copyfile(reference, archive)
        with h5py.File(archive, "r+") as f:  # 250 attempt rows in use (interrupted tries): the next run needs 256+
            rows = 250
            for name in f["attempts"]:
                f["attempts"][name].resize((rows,))
            ids, outcomes = f["attempts/case_id"][()], f["attempts/outcome"][()]
            used = int((ids >= 0).sum())
            ids[used:] = np.arange(rows - used) % rh.CASES
            outcomes[used:] = rh.INTERRUPTED
            f["attempts/case_id"][...] = ids
            f["attempts/outcome"][...] = outcomes
        assert rh.status_json(archive, tmp_path) is not None
        fill(disk.directory)
        r = rh.vibrobed("rerun", archive, "--case", "0", cwd=tmp_path, ranks=3, timeout=120)
        assert r.code == rh.EXIT_INTERNAL, r
        assert any("aborting the job" in line for line in r.vibrobed_lines()), r
        s = rh.status_json(archive, tmp_path)
        assert s is not None and s["done"] == rh.CASES - 1 and s["pending"] == 1, s
        (disk.directory / "filler").unlink()
        r = rh.vibrobed("resume", archive, cwd=tmp_path, ranks=3)
        assert r.code == rh.EXIT_DONE, r
        rh.assert_same_results(archive, reference)
    finally:
        disk.close()


def test_run_when_the_disk_fills_up_during_the_case_loses_nothing(tmp_path):
    """`vibrobed run --out` is a one-case sweep: its archive is allocated before the case starts, so a disk
    that fills while the case runs does not stop it (as test_disk_filling_up_during_a_sweep_loses_nothing)."""
    disk = Tmpfs(tmp_path / "disk", "4m")
    try:
        out = disk.directory / "one.h5"
        job = rh.Job(rh.mpi_args(None, "run", rh.SCENE, "--set", "run.periods=40.0", "--set", "run.transient_periods=10",
                                 "--set", "init.drag_time=10.0",
                                 "--set", "init.free_settle_time=5.0", "--out", out), cwd=tmp_path)
        deadline = time.monotonic() + 120
        while job.seen("settle") is None:  # the first progress line: the case has started
            assert job.process.poll() is None and time.monotonic() < deadline, job.wait()
            time.sleep(0.02)
        fill(disk.directory)
        assert os.statvfs(disk.directory).f_bavail == 0
        r = job.wait()
        assert not crashed(r), r
        assert r.code == rh.EXIT_DONE, r
        s = rh.status_json(out, tmp_path)
        assert s is not None and s["cases"] == 1 and s["done"] == 1, s
        assert not Path(f"{out}.partial").exists(), list(disk.directory.iterdir())
        v = rh.vibrobed("verify", out, cwd=tmp_path)
        assert v.code == 0, v
    finally:
        disk.close()


def as_nobody():
    """Command prefix that drops root (root may write anywhere), or [] for a normal user."""
    if os.geteuid() != 0:
        return []
    if not shutil.which("setpriv"):
        pytest.skip("running as root without setpriv: cannot make a directory unwritable")
    return ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


@pytest.fixture
def readonly_dir():
    """A world-readable scratch directory (outside pytest's private tmp_path) with a read-only subdirectory."""
    scratch = Path(tempfile.mkdtemp(prefix="vibrobed_rel_ro_"))
    scratch.chmod(0o755)
    readonly = scratch / "readonly"
    readonly.mkdir()
    yield scratch, readonly
    readonly.chmod(0o755)
    shutil.rmtree(scratch, ignore_errors=True)


def run_as_nobody(args, cwd):
    env = dict(os.environ, HOME=str(cwd), TMPDIR="/tmp")
    started = time.monotonic()
    p = subprocess.run(as_nobody() + args, cwd=cwd, env=env, capture_output=True, text=True, errors="replace",
                       timeout=120)
    return rh.Result(args, p.returncode, p.stdout, p.stderr, time.monotonic() - started)


@pytest.mark.parametrize("ranks", [None, 2])
def test_sweep_into_an_unwritable_directory_fails_before_any_work(ranks, readonly_dir):
    scratch, readonly = readonly_dir
    campaign = rh.write_campaign(scratch)
    campaign.chmod(0o644)
    readonly.chmod(0o555)
    r = run_as_nobody(rh.mpi_args(ranks, "sweep", campaign, "--out", readonly / "out.h5"), scratch)
    assert not crashed(r), r
    assert r.code == rh.EXIT_BAD_INPUT, r
    assert "not writable" in r.err and str(readonly) in r.err and "sweep of" not in r.err, r
    assert list(readonly.iterdir()) == []
    assert r.seconds < 60


def test_run_into_an_unwritable_directory_fails_before_any_work(readonly_dir):
    scratch, readonly = readonly_dir
    readonly.chmod(0o555)
    r = run_as_nobody([rh.VIBROBED, "run", str(rh.SCENE), "--out", str(readonly / "one.h5")], scratch)
    assert r.code == rh.EXIT_BAD_INPUT, r
    assert "not writable" in r.err and "settle" not in r.err, r
    assert list(readonly.iterdir()) == []


@pytest.mark.parametrize("command", ["resume", "rerun"])
def test_resume_in_an_unwritable_directory_fails_clearly_untouched(command, reference, readonly_dir):
    """The archive is readable but neither it nor its directory is writable: no lock can be taken."""
    scratch, readonly = readonly_dir
    archive = readonly / "campaign.h5"
    shutil.copyfile(reference, archive)
    archive.chmod(0o644)
    readonly.chmod(0o555)
    digest = rh.sha256(archive)
    extra = ["--case", "0"] if command == "rerun" else []
    r = run_as_nobody(rh.mpi_args(2, command, archive, *extra), scratch)
    assert not crashed(r), r
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and str(archive) in lines[0], r
    assert rh.sha256(archive) == digest
    assert sorted(p.name for p in readonly.iterdir()) == ["campaign.h5"]
