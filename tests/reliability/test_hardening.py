"""Hostile input on the archive and runner side (docs/RELIABILITY.md):

- output paths: empty, a file name or path past the documented limits;
- special files (FIFO, device, directory, socket) given as an archive;
- the lock on the archive's identity: links do not let a second writer in;
- refused commands leave no lock and do not touch the archive (bytes, mtime);
- `run --out` archives can be replayed: quoted strings and the --seed survive a rerun;
- a leftover .partial is handled before any work;
- root attributes and datasets of the wrong shape or type are refused, not read;
- row checksums: every byte flipped inside a committed row is found by
  `vibrobed verify`, `status` and the Python reader warn, `rerun --corrupt` repairs."""

import os
import random
import shutil
import signal
import socket
import stat
import subprocess
import time
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pytest

import reliability_helpers as rh

import vibrobed.archive as va

SHORT = ["--set", "run.periods=3", "--set", "run.transient_periods=1", "--set", "init.drag_time=5",
         "--set", "init.free_settle_time=2"]
EXIT_CORRUPT_ROWS = 5


def crashed(r):
    return r.code < 0 or r.code > 128 or "terminate called" in r.err or "Segmentation" in r.err \
        or "filesystem_error" in r.err or "MPI_ABORT" in r.err


def one_line(r, *needles):
    lines = r.vibrobed_lines()
    assert len(lines) == 1, r
    for n in needles:
        assert n in lines[0], r
    return lines[0]


def listing(directory):
    return sorted(p.name for p in Path(directory).iterdir())


@pytest.fixture
def copy_of(reference, tmp_path):
    def make(name="copy.h5"):
        path = tmp_path / name
        shutil.copyfile(reference, path)
        return path
    return make


# ---------------------------------------------------------------- class 2: output paths


@pytest.mark.parametrize("command", ["sweep", "run"])
def test_empty_out_is_refused_with_one_line(command, chaos_campaign, tmp_path):
    args = ["sweep", chaos_campaign] if command == "sweep" else ["run", rh.SCENE, *SHORT]
    before = listing(tmp_path)
    r = rh.vibrobed(*args, "--out", "", cwd=tmp_path)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, "empty")
    assert listing(tmp_path) == before


@pytest.mark.parametrize("ranks", [None, 2])
@pytest.mark.parametrize("length", [201, 229, 240, 300])
def test_too_long_archive_name_is_refused_before_any_work(ranks, length, chaos_campaign, tmp_path):
    out = tmp_path / ("n" * (length - 3) + ".h5")
    r = rh.vibrobed("sweep", chaos_campaign, "--out", out, cwd=tmp_path, ranks=ranks)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, f"{length} bytes", "limit is 200")
    assert not list(tmp_path.glob("n*"))


def test_too_long_run_out_is_refused_before_the_case(tmp_path):
    out = tmp_path / ("r" * 250 + ".h5")
    r = rh.vibrobed("run", rh.SCENE, *SHORT, "--out", out, cwd=tmp_path)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, "limit is 200")
    assert "settle" not in r.err and not list(tmp_path.glob("r*"))


def padded(name, length):
    """A relative path to `name` of exactly `length` bytes ("././...name")."""
    pad = length - len(name)
    assert pad >= 0 and pad % 2 == 0, (name, length)
    return "./" * (pad // 2) + name


@pytest.mark.parametrize("length", [232, 240, 300, 4000])
def test_too_long_path_is_refused_before_any_work(length, chaos_campaign, tmp_path):
    out = padded("x.h5", length)
    for args in (["sweep", chaos_campaign], ["run", rh.SCENE, *SHORT]):
        r = rh.vibrobed(*args, "--out", out, cwd=tmp_path)
        assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
        one_line(r, f"{length} bytes", "limit is 230")
        assert listing(tmp_path) == [] and "settle" not in r.err, r


def test_paths_at_the_limits_work(copy_of, tmp_path):
    """230 bytes for a new archive (sweep on two ranks, through MPI-IO), 238 for an existing one."""
    campaign = rh.write_grid_campaign(tmp_path, "longpath", replicas=1)
    out = padded("m" * 195 + ".h5", 230)
    r = rh.vibrobed("sweep", campaign, "--out", out, cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE, r
    assert (tmp_path / out).exists() and not list(tmp_path.glob("*.partial"))
    archive = copy_of("c.h5")
    r = rh.vibrobed("rerun", padded("c.h5", 238), "--case", "0", cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE, r
    r = rh.vibrobed("resume", padded("c.h5", 240), cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, "240 bytes", "limit is 238")
    assert archive.exists()


# ---------------------------------------------------------------- class 4: special files


def special_files(directory):
    fifo = directory / "fifo.h5"
    os.mkfifo(fifo)
    sock_path = directory / "sock.h5"
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(sock_path))
    folder = directory / "dir.h5"
    folder.mkdir()
    link = directory / "link-to-fifo.h5"
    link.symlink_to(fifo)
    return {"fifo": fifo, "socket": sock_path, "directory": folder, "device": Path("/dev/null"),
            "link to a fifo": link}, sock


@pytest.mark.parametrize("command", ["status", "resume", "rerun", "verify"])
def test_special_files_are_refused_at_once(command, tmp_path):
    files, sock = special_files(tmp_path)
    try:
        for kind, path in files.items():
            args = [command, path] + (["--case", "0"] if command == "rerun" else [])
            r = rh.vibrobed(*args, cwd=tmp_path, timeout=60)
            assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, (kind, r)
            one_line(r, "not a regular file")
            assert r.seconds < 30, (kind, r)
        assert not list(tmp_path.glob("*.lock")) and not list(tmp_path.glob("*.partial"))
    finally:
        sock.close()


def test_python_reader_refuses_a_fifo(tmp_path):
    fifo = tmp_path / "fifo.h5"
    os.mkfifo(fifo)
    with pytest.raises(va.ArchiveError, match="not a regular file"):
        va.open_archive(str(fifo))


# ---------------------------------------------------------------- class 5: the lock on the file's identity


def test_links_to_an_archive_in_use_are_refused(copy_of, tmp_path):
    archive = copy_of("held.h5")
    other_dir = tmp_path / "elsewhere"
    other_dir.mkdir()
    hard = other_dir / "hard.h5"
    os.link(archive, hard)
    soft = other_dir / "soft.h5"
    soft.symlink_to(archive)
    via_dir = tmp_path / "dirlink"
    via_dir.symlink_to(tmp_path)
    gate = tmp_path / "finalise.gate"
    holder = rh.Job(rh.mpi_args(2, "rerun", archive, "--case", "0"), cwd=tmp_path,
                    env={"VIBROBED_TEST_PAUSE": f"finalise={gate}"})
    deadline = time.monotonic() + 120
    while holder.seen("rerun of") is None:
        assert time.monotonic() < deadline and holder.process.poll() is None, holder.wait()
        time.sleep(0.05)
    try:
        for path in (hard, soft, via_dir / "held.h5", archive):
            for args in (["resume", path], ["rerun", path, "--case", "1"]):
                r = rh.vibrobed(*args, cwd=tmp_path, ranks=2)
                assert r.code == rh.EXIT_BAD_INPUT, r
                one_line(r, "in use by another vibrobed run")
        assert holder.process.poll() is None
    finally:
        gate.touch()
    r = holder.wait()
    assert r.code == rh.EXIT_DONE, r
    kinds = rh.runs_table(archive)[0]
    assert kinds == ["sweep", "rerun"], kinds  # the reference sweep and the one rerun: no refused command added a row
    assert not list(tmp_path.glob("*.lock")) and not list(other_dir.glob("*.lock"))


def test_two_sweeps_through_a_directory_link_exclude_each_other(chaos_campaign, tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    alias = tmp_path / "alias"
    alias.symlink_to(real)
    gate = tmp_path / "finalise.gate"
    first = rh.Job(rh.mpi_args(2, "sweep", chaos_campaign, "--out", real / "a.h5"), cwd=tmp_path,
                   env={"VIBROBED_TEST_PAUSE": f"create={gate}"})
    deadline = time.monotonic() + 120
    while not (real / "a.h5.partial").exists():
        assert time.monotonic() < deadline and first.process.poll() is None, first.wait()
        time.sleep(0.05)
    try:
        r = rh.vibrobed("sweep", chaos_campaign, "--out", alias / "a.h5", cwd=tmp_path, ranks=2)
        assert r.code == rh.EXIT_BAD_INPUT, r
        one_line(r, "in use by another vibrobed run")
    finally:
        gate.touch()
    assert first.wait().code == rh.EXIT_DONE


# ---------------------------------------------------------------- class 6: refusals leave no trace


def damaged_campaign_text(path):
    with h5py.File(path, "r+") as f:
        ds = f["provenance/campaign_text"]
        text = bytearray(ds[()])
        text[: len(b"[campaign]")] = b"[campaign!"
        ds[()] = np.bytes_(bytes(text))


REFUSALS = {
    "case out of range": (["rerun", "--case", "12"], None),
    "negative case": (["rerun", "--case", "-1"], None),
    "malformed where": (["rerun", "--where", "gamma === 5"], None),
    "unknown where key": (["rerun", "--where", "nosuch == 1"], None),
    "campaign text no longer parses (rerun)": (["rerun", "--case", "0"], damaged_campaign_text),
    "campaign text no longer parses (resume)": (["resume"], damaged_campaign_text),
}


@pytest.mark.parametrize("ranks", [None, 2])
@pytest.mark.parametrize("name", list(REFUSALS))
def test_refused_command_creates_no_lock_and_keeps_the_mtime(name, ranks, copy_of, tmp_path):
    archive = copy_of()
    args, damage = REFUSALS[name]
    if damage:
        damage(archive)
    old = time.time() - 3600
    os.utime(archive, (old, old))
    before = (rh.sha256(archive), archive.stat().st_mtime_ns, listing(tmp_path))
    r = rh.vibrobed(args[0], archive, *args[1:], cwd=tmp_path, ranks=ranks)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    assert len(r.vibrobed_lines()) == 1, r
    assert (rh.sha256(archive), archive.stat().st_mtime_ns, listing(tmp_path)) == before


# ---------------------------------------------------------------- class 7: run --out archives replay


@pytest.mark.parametrize("extra", [
    ["--set", "scene.name=quote \" and back\\slash", "--set", "run.integrator=gear"],
    ["--set", "scene.name=2024", "--set", 'run.integrator="verlet"'],
    ["--set", "scene.name=a 'single' and a # hash"],
])
def test_run_out_archive_replays_with_its_seed(extra, tmp_path):
    out = tmp_path / "one.h5"
    r = rh.vibrobed("run", rh.SCENE, *SHORT, *extra, "--seed", "987654321", "--out", out, cwd=tmp_path)
    assert r.code == rh.EXIT_DONE, r
    with h5py.File(out, "r") as f:
        text = f["provenance/campaign_text"][()].decode()
        seed = int(f["cases/seed"][0])
        hash_before = int(f["cases/state_hash"][0])
    campaign = tomllib.loads(text)  # properly quoted TOML
    # The seed the case ran with is the campaign's case_seed; run.seed is not a campaign key.
    assert seed == 987654321 and campaign["campaign"]["case_seed"] == 987654321, text
    assert "run.seed" not in campaign.get("set", {}), text
    r = rh.vibrobed("rerun", out, "--case", "0", cwd=tmp_path)
    assert r.code == rh.EXIT_DONE, r
    with h5py.File(out, "r") as f:
        assert int(f["cases/seed"][0]) == 987654321
        assert int(f["cases/state_hash"][0]) == hash_before  # the same case, bit for bit
    v = rh.vibrobed("verify", out, cwd=tmp_path)
    assert v.code == 0, v


# ---------------------------------------------------------------- class 11: a leftover .partial


def test_run_out_refuses_a_partial_directory_before_the_case(tmp_path):
    out = tmp_path / "one.h5"
    Path(f"{out}.partial").mkdir()
    r = rh.vibrobed("run", rh.SCENE, *SHORT, "--out", out, cwd=tmp_path)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, "not a regular file")
    assert "settle" not in r.err and r.seconds < 30, r
    assert not out.exists() and listing(tmp_path) == ["one.h5.partial"]


@pytest.mark.parametrize("leftover", ["empty file", "stale archive"])
def test_run_out_replaces_a_stale_partial_file_as_the_sweep_does(leftover, reference, tmp_path):
    """run --out is a one-case sweep: it holds the archive's lock, so a regular .partial is a dead creation's."""
    out = tmp_path / "one.h5"
    partial = Path(f"{out}.partial")
    if leftover == "empty file":
        partial.touch()
    else:
        shutil.copyfile(reference, partial)
    r = rh.vibrobed("run", rh.SCENE, *SHORT, "--out", out, cwd=tmp_path)
    assert r.code == rh.EXIT_DONE, r
    assert not partial.exists()
    s = rh.status_json(out, tmp_path)
    assert s["cases"] == 1 and s["done"] == 1, s


@pytest.mark.parametrize("ranks", [None, 2])
def test_sweep_refuses_a_partial_directory_without_a_lock(ranks, chaos_campaign, tmp_path):
    out = tmp_path / "s.h5"
    Path(f"{out}.partial").mkdir()
    r = rh.vibrobed("sweep", chaos_campaign, "--out", out, cwd=tmp_path, ranks=ranks)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    one_line(r, "not a regular file")
    assert listing(tmp_path) == ["s.h5.partial"]


def test_sweep_replaces_a_stale_partial_file(tmp_path):
    campaign = rh.write_grid_campaign(tmp_path, "stale", replicas=1)
    out = tmp_path / "s.h5"
    Path(f"{out}.partial").write_bytes(b"")
    r = rh.vibrobed("sweep", campaign, "--out", out, cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE, r
    assert not Path(f"{out}.partial").exists()


# ---------------------------------------------------------------- class 13: a stop during creation


def test_sigterm_during_creation_exits_75_and_leaves_no_partial(chaos_campaign, tmp_path):
    out = tmp_path / "stopped.h5"
    gate = tmp_path / "create.gate"
    job = rh.Job([rh.VIBROBED, "sweep", chaos_campaign, "--out", str(out)], cwd=tmp_path,
                 env={"VIBROBED_TEST_PAUSE": f"create={gate}"})
    deadline = time.monotonic() + 120
    while not Path(f"{out}.partial").exists():
        assert time.monotonic() < deadline and job.process.poll() is None, job.wait()
        time.sleep(0.05)
    job.signal_all(signal.SIGTERM)
    time.sleep(0.3)
    gate.touch()
    r = job.wait()
    assert r.code == rh.EXIT_RESUMABLE, r
    assert "while the archive was created" in r.err, r
    assert out.exists() and not Path(f"{out}.partial").exists()
    assert set(rh.case_status(out)[0]) == {rh.PENDING}


# ---------------------------------------------------------------- HDF5 shapes and types


def rewrite_attr(path, name, value):
    with h5py.File(path, "r+") as f:
        del f.attrs[name]
        f.attrs[name] = value


SHAPE_DAMAGE = {
    "cases as an array": lambda p: rewrite_attr(p, "cases", np.array([12, 12, 12], dtype=np.int64)),
    "schema_version as an array": lambda p: rewrite_attr(p, "schema_version", np.array([2, 2], dtype=np.int64)),
    "max_periods as a float": lambda p: rewrite_attr(p, "max_periods", 4.5),
    "max_periods past int": lambda p: rewrite_attr(p, "max_periods", np.int64(1) << 40),
    "campaign_name as an array": lambda p: rewrite_attr(p, "campaign_name", np.array([b"a" * 64] * 8)),
    "axes as an array": lambda p: rewrite_attr(p, "axes", np.array([b"drive.gamma", b"tube.dc"])),
    "format as an array": lambda p: rewrite_attr(p, "format", np.array([b"vibrobed-archive"] * 4)),
}


def replace_dataset(path, name, make):
    with h5py.File(path, "r+") as f:
        old = f[name][()]
        attrs = dict(f[name].attrs)
        del f[name]
        ds = f.create_dataset(name, data=make(old))
        for k, v in attrs.items():
            ds.attrs[k] = v


SHAPE_DAMAGE.update({
    "status stored as floats": lambda p: replace_dataset(p, "cases/status", lambda v: v.astype(np.float64)),
    "reason stored as numbers": lambda p: replace_dataset(p, "cases/reason", lambda v: np.zeros(len(v))),
    "campaign text as an array": lambda p: replace_dataset(p, "provenance/campaign_text",
                                                           lambda v: np.array([v, v])),
})


@pytest.mark.parametrize("command", ["status", "resume", "rerun", "verify"])
@pytest.mark.parametrize("name", list(SHAPE_DAMAGE))
def test_wrongly_shaped_attributes_and_datasets_are_refused(name, command, copy_of, tmp_path):
    archive = copy_of()
    SHAPE_DAMAGE[name](archive)
    digest = rh.sha256(archive)
    args = [command, archive] + (["--case", "0"] if command == "rerun" else [])
    r = rh.vibrobed(*args, cwd=tmp_path)
    assert not crashed(r) and r.code == rh.EXIT_BAD_INPUT, r
    assert len(r.vibrobed_lines()) == 1 and str(archive) in r.vibrobed_lines()[0], r
    assert rh.sha256(archive) == digest and not rh.sidecars(archive)


# ---------------------------------------------------------------- row checksums


def checksummed_regions(path):
    """[(column, row, offset, size)]: where each committed row of each checksummed dataset lies in the file."""
    regions = []
    with h5py.File(path, "r") as f:
        columns = f["cases/row_checksum"].attrs["columns"].decode().split("\n") + ["cases/row_checksum"]
        status = f["cases/status"][()]
        for name in columns:
            ds = f[name]
            offset = ds.id.get_offset()
            assert offset is not None, name  # contiguous
            row_bytes = ds.id.get_storage_size() // ds.shape[0]
            for row in np.nonzero((status == rh.DONE) | (status == rh.FAILED))[0]:
                regions.append((name, int(row), offset + int(row) * row_bytes, row_bytes))
    return regions


def flip_bytes(path, flips):
    with open(path, "r+b") as f:
        for offset, mask in flips:
            f.seek(offset)
            byte = f.read(1)[0]
            f.seek(offset)
            f.write(bytes([byte ^ mask]))


def test_a_clean_archive_verifies(reference, tmp_path):
    r = rh.vibrobed("verify", reference, cwd=tmp_path)
    assert r.code == 0, r
    assert f"{rh.CASES} of {rh.CASES} committed case rows match" in r.err, r
    assert va.open_archive(str(reference)).corrupt_rows() == []


def test_every_flip_inside_a_result_row_is_caught(reference, tmp_path):
    """Per file copy, one byte flipped in each committed row (a different dataset of
    the row each time, a random offset and mask): verify must name every such row
    (or refuse the file), the Python reader must find the same rows."""
    rng = random.Random(20261218)
    regions = checksummed_regions(reference)
    by_column = {}
    for name, row, offset, size in regions:
        by_column.setdefault(name, []).append((row, offset, size))
    made = caught = reader_caught = 0
    missed = []
    rounds = 3
    for name, rows in sorted(by_column.items()):
        for k in range(rounds):
            path = tmp_path / "flipped.h5"
            shutil.copyfile(reference, path)
            flips, expected = [], set()
            for row, offset, size in rows:
                at = offset + (rng.randrange(size) if k else size - 1 - (row % size))
                flips.append((at, rng.randrange(1, 256)))
                expected.add(row)
            flip_bytes(path, flips)
            made += len(flips)
            r = rh.vibrobed("verify", path, cwd=tmp_path)
            assert not crashed(r) and r.code in (EXIT_CORRUPT_ROWS, rh.EXIT_BAD_INPUT), (name, r)
            if r.code == rh.EXIT_BAD_INPUT:  # refused as corrupt (e.g. a status out of range): found too
                caught += len(flips)
                reader_caught += len(flips)
                continue
            named = {int(line.split("case ")[1].split(":")[0]) for line in r.out.splitlines()}
            caught += len(expected & named)
            missed += [(name, row) for row in expected - named]
            try:
                with pytest.warns(va.CorruptRowsWarning):
                    a = va.open_archive(str(path))
                reader_caught += len(expected & set(a.corrupt_rows()))
                a.close()
            except va.ArchiveError:
                reader_caught += len(flips)
    print(f"\nrow checksum: {caught} caught of {made} byte flips (Python reader: {reader_caught})")
    assert made >= 2 * len(by_column) * rh.CASES
    assert not missed and caught == made and reader_caught == made, missed[:20]


def test_status_warns_and_rerun_corrupt_repairs(reference, copy_of, tmp_path):
    archive = copy_of()
    regions = [r for r in checksummed_regions(archive) if r[0] == "cases/delta_z_mean" and r[1] in (2, 7)]
    flip_bytes(archive, [(offset + 3, 0x10) for _, _, offset, _ in regions])
    s = subprocess.run([rh.VIBROBED, "status", str(archive)], capture_output=True, text=True, timeout=60)
    assert s.returncode == 0 and "2 case row(s)" in s.stderr and "(case 2 7)" in s.stderr, s.stderr
    v = rh.vibrobed("verify", archive, cwd=tmp_path)
    assert v.code == EXIT_CORRUPT_ROWS and len(v.out.splitlines()) == 2, v
    r = rh.vibrobed("rerun", archive, "--corrupt", cwd=tmp_path, ranks=2)
    assert r.code == rh.EXIT_DONE and "2 of 12 cases" in r.err, r
    assert rh.vibrobed("verify", archive, cwd=tmp_path).code == 0
    rh.assert_same_results(archive, reference)
