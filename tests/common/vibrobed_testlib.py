"""What the Python test suites share (tests/app, tests/reliability): the vibrobed
binary, jobs under mpirun in their own session (signalled and killed as a
whole, stderr collected as it arrives), and archive comparisons (bitwise, per
column). Each suite adds its own campaign and fixtures.

ctest sets VIBROBED (the binary) and VIBROBED_SOURCE_DIR plus the MPI settings
of tools/env.sh; outside ctest the settings are defaulted here.
"""

import hashlib
import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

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
os.environ.pop("VIBROBED_TEST_PAUSE", None)  # only tests that want a pause set it, per job

# Exit codes (include/vibrobed/campaign/runner.hpp).
EXIT_DONE, EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_SOME_FAILED, EXIT_RESUMABLE = 0, 1, 2, 4, 75
# Case status values and attempt outcomes (docs/ARCHIVE.md).
PENDING, RUNNING, DONE, FAILED = 0, 1, 2, 3
INTERRUPTED, SUPERSEDED = 0, 4

# /cases columns that legitimately differ between two runs of the same case.
TIMING_COLUMNS = {"wall_s", "timed_wall_s", "start_time", "end_time", "sub_particle_steps_per_s", "profile_s",
                  "worker_rank", "host",
                  "row_checksum"}  # covers the row's timing columns too

TIMEOUT = 300  # seconds, for any one vibrobed invocation


def _binary():
    path = os.environ.get("VIBROBED")
    if not path:
        for build in ("build", "build-rel"):
            candidate = SOURCE_DIR / build / "src" / "app" / "vibrobed"
            if candidate.exists():
                path = str(candidate)
                break
    if not path or not Path(path).exists():
        pytest.exit("set VIBROBED to the vibrobed binary (ctest does)", returncode=3)
    return str(Path(path).resolve())


VIBROBED = _binary()


# ---------------------------------------------------------------- campaigns

def grid_campaign_text(name, replicas, output=None, extra=""):
    """The test suites' campaign: Γ {5, 7} × Dc {30, 18} × `replicas`, 4 periods of
    the paper scene with a short settle and no pre-shake (cases of about a second);
    `extra` is appended. replicas=None leaves campaign.replicas out (adaptive campaigns)."""
    out = f'output = "{output}"\n' if output else ""
    reps = f"replicas = {replicas}\n" if replicas is not None else ""
    return f"""[campaign]
name = "{name}"
scene = "{SCENE}"
{reps}seed = 20260101
{out}
[set]
"run.periods" = 4.0
"run.transient_periods" = 1
"init.drag_time" = 10.0
"init.free_settle_time" = 5.0
"init.preshake_periods" = 0

[axes]
"drive.gamma" = [5.0, 7.0]
"tube.dc" = [30.0, 18.0]
{extra}"""


def write_grid_campaign(directory, name, replicas, output=None, extra=""):
    path = Path(directory) / f"{name}.toml"
    path.write_text(grid_campaign_text(name, replicas, output, extra))
    return path


# ---------------------------------------------------------------- processes

class Result:
    def __init__(self, args, code, out, err, seconds):
        self.args, self.code, self.out, self.err, self.seconds = args, code, out, err, seconds

    def vibrobed_lines(self):
        """stderr lines of vibrobed itself (not mpirun's banners)."""
        return [line for line in self.err.splitlines() if line.startswith("vibrobed")]

    def __repr__(self):
        return (f"<{' '.join(map(str, self.args))}: exit {self.code} after {self.seconds:.1f} s\n"
                f"--- stdout\n{self.out[-3000:]}\n--- stderr\n{self.err[-3000:]}>")


def mpi_args(ranks, *args):
    """vibrobed under mpirun with `ranks` ranks, or as an MPI singleton when ranks is None."""
    command = [VIBROBED, *map(str, args)]
    return command if ranks is None else ["mpirun", "-n", str(ranks), *command]


def _stat_fields(pid):
    stat = Path(f"/proc/{pid}/stat").read_text()
    return stat[stat.rindex(")") + 2:].split()


def session_pids(sid):
    """Live processes of session `sid` (mpirun's and its ranks: Open MPI gives each rank its own process group)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = _stat_fields(entry)
        except (OSError, ValueError):
            continue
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


def wait_session_gone(sid, timeout=60):
    deadline = time.monotonic() + timeout
    while session_pids(sid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not session_pids(sid), f"processes of session {sid} still alive: {session_pids(sid)}"


def rank_pids(sid):
    """{MPI rank: pid} of the vibrobed ranks of a job (from OMPI_COMM_WORLD_RANK in their environment)."""
    ranks = {}
    for pid in session_pids(sid):
        try:
            if Path(f"/proc/{pid}/comm").read_text().strip() != "vibrobed":
                continue
            env = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
        except OSError:
            continue
        for item in env:
            if item.startswith(b"OMPI_COMM_WORLD_RANK="):
                ranks[int(item.split(b"=", 1)[1])] = pid
    return ranks


class Job:
    """A vibrobed (usually under mpirun) in its own session, so it can be signalled as a whole.
    A thread collects its stderr lines with their arrival times (the chaos test triggers kills on them)."""

    def __init__(self, args, cwd, env=None):
        self.args = args
        self.started = time.monotonic()
        self.process = subprocess.Popen(args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                        errors="replace", start_new_session=True,
                                        env=None if env is None else {**os.environ, **env})
        self.err_lines = []  # (seconds since start, line)
        self._out = []
        self._threads = [threading.Thread(target=self._read, args=(self.process.stderr, True), daemon=True),
                         threading.Thread(target=self._read, args=(self.process.stdout, False), daemon=True)]
        for t in self._threads:
            t.start()
        LIVE_JOBS.append(self)

    def _read(self, stream, is_err):
        for line in stream:
            if is_err:
                self.err_lines.append((time.monotonic() - self.started, line.rstrip("\n")))
            else:
                self._out.append(line)

    def seen(self, text):
        """Seconds since start at which a stderr line containing `text` arrived, or None."""
        for t, line in list(self.err_lines):
            if text in line:
                return t
        return None

    def signal_all(self, sig):
        signal_job(self.process, sig)

    def signal_mpirun(self, sig):
        os.kill(self.process.pid, sig)

    def kill(self):
        """kill -9 of the whole job: mpirun and every rank at once; returns when all are gone."""
        self.signal_all(signal.SIGKILL)
        self.process.wait(timeout=60)
        wait_session_gone(self.process.pid)
        self._finish()

    def _finish(self):
        for t in self._threads:
            t.join(timeout=30)
        if self in LIVE_JOBS:
            LIVE_JOBS.remove(self)

    def wait(self, timeout=TIMEOUT):
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.signal_all(signal.SIGKILL)
            self.process.wait(timeout=60)
            self._finish()
            raise AssertionError(f"{self.args} did not finish within {timeout} s (killed)\n"
                                 + "\n".join(line for _, line in self.err_lines[-40:]))
        self._finish()
        wait_session_gone(self.process.pid)
        return self.result()

    def result(self):
        err = "\n".join(line for _, line in self.err_lines)
        return Result(self.args, self.process.returncode, "".join(self._out), err, time.monotonic() - self.started)


LIVE_JOBS = []


def kill_stray_jobs():
    """Kills whatever a test left running (after a failure), so it cannot touch later tests' files."""
    while LIVE_JOBS:
        job = LIVE_JOBS.pop()
        if job.process.poll() is None or session_pids(job.process.pid):
            job.signal_all(signal.SIGKILL)
            job.process.wait(timeout=30)


def run(args, cwd, timeout=TIMEOUT, env=None):
    return Job(args, cwd, env).wait(timeout)


def vibrobed(*args, cwd, ranks=None, timeout=TIMEOUT, env=None):
    """Runs vibrobed ARGS, under `mpirun -n ranks` unless ranks is None."""
    return run(mpi_args(ranks, *args), cwd, timeout, env)


def status_json(archive, cwd):
    """`vibrobed status --json`, or None while the archive cannot be read."""
    r = subprocess.run([VIBROBED, "status", "--json", str(archive)], cwd=cwd, capture_output=True, text=True,
                       errors="replace", timeout=60)
    if r.returncode != 0:
        return None
    return json.loads(r.stdout)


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


def differing_columns(path, reference):
    got, want = result_columns(path), result_columns(reference)
    assert sorted(got) == sorted(want), (sorted(got), sorted(want))
    return [k for k in want if not same_bits(got[k], want[k])]


def assert_same_results(path, reference):
    """Bitwise equal results: the three headline columns, then every non-timing /cases column and
    every /aggregates column."""
    got, want = result_columns(path), result_columns(reference)
    for key in ("cases/state_hash", "cases/delta_z", "cases/I"):
        assert same_bits(got[key], want[key]), f"{key} differs from the reference:\n{got[key]}\n{want[key]}"
    differing = differing_columns(path, reference)
    assert not differing, f"{path}: columns differ from the reference {reference}: {differing}"


def case_rows_equal(path, reference, cases):
    """The cases (ids) of `cases` whose non-timing /cases rows differ between the two archives."""
    got = {k: v for k, v in result_columns(path).items() if k.startswith("cases/")}
    want = {k: v for k, v in result_columns(reference).items() if k.startswith("cases/")}
    bad = []
    for c in cases:
        if any(not same_bits(got[k][c], want[k][c]) for k in want):
            bad.append(c)
    return bad


def used_attempts(path):
    """(case_id, outcome, run, reason) of the attempt rows in use."""
    with h5py.File(path, "r") as f:
        ids = f["attempts/case_id"][()]
        used = ids >= 0
        return (ids[used], f["attempts/outcome"][()][used], f["attempts/run"][()][used],
                [r.split(b"\0")[0].decode() for r in f["attempts/reason"][()][used]])


def runs_table(path):
    with h5py.File(path, "r") as f:
        kinds = [k.split(b"\0")[0].decode() for k in f["runs/kind"][()]]
        return kinds, f["runs/exit_code"][()], f["runs/end_time"][()]


def case_status(path):
    with h5py.File(path, "r") as f:
        return f["cases/status"][()], [r.split(b"\0")[0].decode() for r in f["cases/reason"][()]]


def sidecars(path):
    """The .partial and .lock files next to `path` that exist."""
    return [p for p in (Path(f"{path}.partial"), Path(f"{path}.lock")) if p.exists()]
