"""Shared helpers for the campaign integration tests (real mpirun, real archives).

ctest sets VIBROBED (the binary) and VIBROBED_SOURCE_DIR plus the MPI settings of
tools/env.sh. By hand:

    source tools/env.sh
    VIBROBED=build-it/src/app/vibrobed /usr/bin/python3 -m pytest -q tests/app
"""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

# The test modules import these helpers as `vibrobed_app_tests`, not `conftest`: the
# name `conftest` is ambiguous when pytest collects another test directory with
# its own conftest.py (tests/tools) in the same session.
sys.modules.setdefault("vibrobed_app_tests", sys.modules[__name__])

SOURCE_DIR = Path(os.environ.get("VIBROBED_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENE = SOURCE_DIR / "campaigns" / "scenes" / "maeno1995.toml"

# The settings of tools/env.sh, for runs outside ctest.
for _key, _value in {
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
    "OMPI_MCA_btl": "self,vader,tcp",
    "OMPI_MCA_btl_tcp_if_include": "lo",
    "OMPI_MCA_oob_tcp_if_include": "lo",
    "OMPI_MCA_pml": "ob1",
}.items():
    os.environ.setdefault(_key, _value)
if os.geteuid() == 0:
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")

# Exit codes (include/vibrobed/campaign/runner.hpp).
EXIT_DONE, EXIT_BAD_INPUT, EXIT_SOME_FAILED, EXIT_RESUMABLE = 0, 2, 4, 75
# Case status values.
PENDING, RUNNING, DONE, FAILED = 0, 1, 2, 3
# Attempt outcomes.
INTERRUPTED, SUPERSEDED = 0, 4

# /cases columns that legitimately differ between two runs of the same case.
TIMING_COLUMNS = {"wall_s", "timed_wall_s", "start_time", "end_time", "sub_particle_steps_per_s", "profile_s",
                  "worker_rank", "host"}

CASES = 8  # 2 x 2 grid points x 2 replicas
TIMEOUT = 300  # seconds, for any one vibrobed invocation


def _binary():
    path = os.environ.get("VIBROBED")
    if not path:
        for build in ("build", "build-it"):
            candidate = SOURCE_DIR / build / "src" / "app" / "vibrobed"
            if candidate.exists():
                path = str(candidate)
                break
    if not path or not Path(path).exists():
        pytest.exit("set VIBROBED to the vibrobed binary (ctest does)", returncode=3)
    return str(Path(path).resolve())


VIBROBED = _binary()


def campaign_text(name="tiny", extra=""):
    """The tiny campaign of these tests: 8 cases of well under a second each."""
    return f"""[campaign]
name = "{name}"
scene = "{SCENE}"
replicas = 2
seed = 20260101

[set]
"run.periods" = 4.0
"run.transient_periods" = 1
"init.drag_time" = 10.0
"init.free_settle_time" = 5.0

[axes]
"drive.gamma" = [5.0, 7.0]
"tube.dc" = [30.0, 18.0]
{extra}"""


FAILING_OVERRIDE = """
[[override]]
where = { "drive.gamma" = 7.0, "tube.dc" = 18.0 }
set = { "run.dt" = 0.05 }
"""
# Cases of that grid point (grid index 3, replicas 0 and 1).
FAILING_CASES = [6, 7]


def write_campaign(directory, name="tiny", extra=""):
    path = Path(directory) / f"{name}.toml"
    path.write_text(campaign_text(name, extra))
    return path


# ---------------------------------------------------------------- processes

class Result:
    def __init__(self, args, code, out, err, seconds):
        self.args, self.code, self.out, self.err, self.seconds = args, code, out, err, seconds

    def __repr__(self):
        return (f"<{' '.join(map(str, self.args))}: exit {self.code} after {self.seconds:.1f} s\n"
                f"--- stdout\n{self.out[-3000:]}\n--- stderr\n{self.err[-3000:]}>")


def mpi_args(ranks, *args):
    """vibrobed under mpirun with `ranks` ranks, or as an MPI singleton when ranks is None."""
    command = [VIBROBED, *map(str, args)]
    return command if ranks is None else ["mpirun", "-n", str(ranks), *command]


def session_pids(sid):
    """Live processes of session `sid` (mpirun's and its ranks: Open MPI gives each rank its own process group)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if int(fields[3]) == sid and fields[0] != "Z":
            pids.append(int(entry))
    return pids


def signal_job(process, sig):
    """Sends `sig` to every process group of the job started in its own session (the whole job)."""
    groups = set()
    for pid in session_pids(process.pid):
        try:
            groups.add(os.getpgid(pid))
        except ProcessLookupError:
            pass
    for group in groups:
        try:
            os.killpg(group, sig)
        except ProcessLookupError:
            pass


def wait_session_gone(sid, timeout=30):
    deadline = time.monotonic() + timeout
    while session_pids(sid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not session_pids(sid), f"processes of session {sid} still alive after SIGKILL"


class Job:
    """A vibrobed (usually under mpirun) running in its own session, so it can be signalled as a whole."""

    def __init__(self, args, cwd, env=None):
        self.args = args
        self.started = time.monotonic()
        self.process = subprocess.Popen(args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                        start_new_session=True, env=dict(os.environ, **(env or {})))
        _LIVE_JOBS.append(self)

    def signal_all(self, sig):
        signal_job(self.process, sig)

    def signal_mpirun(self, sig):
        os.kill(self.process.pid, sig)

    def kill(self):
        """kill -9 of the whole job: mpirun and every rank at once."""
        self.signal_all(signal.SIGKILL)
        self.process.wait(timeout=30)
        wait_session_gone(self.process.pid)

    def wait(self, timeout=TIMEOUT):
        try:
            out, err = self.process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            out, err = self.process.communicate()
            raise AssertionError(f"{self.args} did not finish within {timeout} s\n{err[-3000:]}")
        finally:
            if self in _LIVE_JOBS:
                _LIVE_JOBS.remove(self)
        return Result(self.args, self.process.returncode, out, err, time.monotonic() - self.started)


_LIVE_JOBS = []


@pytest.fixture(autouse=True)
def _no_stray_jobs():
    """Whatever a test leaves running (after a failure) is killed, so it cannot touch later tests' files."""
    yield
    while _LIVE_JOBS:
        job = _LIVE_JOBS.pop()
        if job.process.poll() is None or session_pids(job.process.pid):
            job.signal_all(signal.SIGKILL)
            job.process.wait(timeout=30)


def run(args, cwd, timeout=TIMEOUT):
    job = Job(args, cwd)
    return job.wait(timeout)


def vibrobed(*args, cwd, ranks=None, timeout=TIMEOUT):
    """Runs vibrobed ARGS, under `mpirun -n ranks` unless ranks is None."""
    return run(mpi_args(ranks, *args), cwd, timeout)


def status_json(archive, cwd):
    """`vibrobed status --json`, or None while the archive cannot be read (not created yet)."""
    r = subprocess.run([VIBROBED, "status", "--json", str(archive)], cwd=cwd, capture_output=True, text=True,
                       timeout=60)
    if r.returncode != 0:
        return None
    return json.loads(r.stdout)


def wait_for_progress(job, archive, cwd, min_done=2, timeout=TIMEOUT):
    """Polls `vibrobed status` until >= min_done cases are done and some are still pending."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert job.process.poll() is None, f"the job ended early: {job.wait()}"
        s = status_json(archive, cwd)
        if s is not None and s["done"] >= min_done:
            assert s["pending"] >= 1, f"the campaign got too far before the test could interrupt it: {s}"
            return s
        time.sleep(0.05)
    raise AssertionError(f"no progress in {archive} within {timeout} s")


# ---------------------------------------------------------------- archives

def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def read_group(path, group):
    with h5py.File(path, "r") as f:
        return {name: f[group][name][()] for name in f[group]}


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind in "SUO":
        return bool(np.array_equal(a, b))
    return np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()


def result_columns(path):
    """Every /cases dataset but the timing ones, and every /aggregates dataset."""
    cases = {f"cases/{k}": v for k, v in read_group(path, "cases").items() if k not in TIMING_COLUMNS}
    aggregates = {f"aggregates/{k}": v for k, v in read_group(path, "aggregates").items()}
    return {**cases, **aggregates}


def assert_same_results(path, reference):
    """Bitwise equal results: the three headline columns, then every non-timing column."""
    got, want = result_columns(path), result_columns(reference)
    for key in ("cases/state_hash", "cases/delta_z", "cases/I"):
        assert same_bits(got[key], want[key]), f"{key} differs from the reference:\n{got[key]}\n{want[key]}"
    assert sorted(got) == sorted(want)
    differing = [k for k in want if not same_bits(got[k], want[k])]
    assert not differing, f"{path}: columns differ from the reference {reference}: {differing}"


def used_attempts(path):
    """(case_id, outcome, run, reason) of the attempt rows in use."""
    with h5py.File(path, "r") as f:
        ids = f["attempts/case_id"][()]
        used = ids >= 0
        return (ids[used], f["attempts/outcome"][()][used], f["attempts/run"][()][used],
                [r.decode() for r in f["attempts/reason"][()][used]])


def runs_table(path):
    with h5py.File(path, "r") as f:
        kinds = [k.decode() for k in f["runs/kind"][()]]
        return kinds, f["runs/exit_code"][()], f["runs/end_time"][()]


def case_status(path):
    with h5py.File(path, "r") as f:
        return f["cases/status"][()], [r.decode() for r in f["cases/reason"][()]]


# ---------------------------------------------------------------- shared archives

@pytest.fixture(scope="session")
def shared_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("shared")


@pytest.fixture(scope="session")
def reference(shared_dir):
    """One uninterrupted run of the tiny campaign (mpirun -n 3), shared by every test that compares results."""
    campaign = write_campaign(shared_dir)
    archive = shared_dir / "reference.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=shared_dir, ranks=3)
    assert r.code == EXIT_DONE, r
    status, _ = case_status(archive)
    assert list(status) == [DONE] * CASES
    return archive


@pytest.fixture(scope="session")
def failing_archive(shared_dir):
    """The tiny campaign with one grid point forced to fail (dt above the stability limit), and its sweep's result."""
    campaign = write_campaign(shared_dir, name="failing", extra=FAILING_OVERRIDE)
    archive = shared_dir / "failing.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=shared_dir, ranks=3)
    return archive, r


@pytest.fixture
def campaign(tmp_path):
    return write_campaign(tmp_path)
