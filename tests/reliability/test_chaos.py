"""Chaos: the 12-case campaign under `mpirun -n 3`, kill -9 of the whole job at
seeded random moments, resumed each time; then the archive must equal an
uninterrupted run bit for bit and every case must be done exactly once.

Kill moments: during archive creation (VIBROBED_TEST_PAUSE=create=0.5 widens
that window; the sweep is then run again and must clean up the .partial), at a
random moment of a sweep or resume, and during final aggregation
(VIBROBED_TEST_PAUSE=finalise=0.5). The kills are spread over rounds; each
round starts a fresh archive and ends with a complete one, which is checked.
After every kill: the archive (if created) is readable, and every case
committed before is still committed with the same bits ("data lost" counts
the ones that are not).

The default suite runs 3 kills (test_short_chaos); `long.chaos` (pytest -m
long) runs 20 (VIBROBED_CHAOS_KILLS) and the single-rank kills.
VIBROBED_CHAOS_SEED repeats a run."""

import os
import random
import signal
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import reliability_helpers as rh

PAUSE = 0.5  # seconds, of VIBROBED_TEST_PAUSE at the create and finalise points
START_SHARE = 0.25  # about the share of mpirun's start-up and the archive's creation in a sweep's time
RANDOM_PER_ROUND = 3


def chaos_seed():
    seed = int(os.environ.get("VIBROBED_CHAOS_SEED", str(int(time.time()) % 1_000_000)))
    print(f"\nchaos seed {seed} (repeat with VIBROBED_CHAOS_SEED={seed})")
    return seed


def done_cases(archive):
    status, _ = rh.case_status(archive)
    return {c for c, s in enumerate(status) if s == rh.DONE}


class Chaos:
    def __init__(self, seed, reference, campaign, workdir):
        self.rng = random.Random(seed)
        self.reference, self.campaign, self.workdir = reference, campaign, Path(workdir)
        self.reference_s = rh.REFERENCE_SECONDS[0] if rh.REFERENCE_SECONDS else 10.0
        self.kills = Counter()  # kind of moment -> kills that landed there
        self.missed = 0  # planned kills whose job finished first
        self.invocations = 0
        self.lost = []  # (round, case, what)
        self.log = []

    # ------------------------------------------------------------ one invocation

    def start(self, archive, pause):
        if archive.exists():
            args = rh.mpi_args(3, "resume", archive)
        else:
            args = rh.mpi_args(3, "sweep", self.campaign, "--out", archive)
        self.invocations += 1
        env = {"VIBROBED_TEST_PAUSE": pause} if pause else {"VIBROBED_TEST_PAUSE": ""}
        return rh.Job(args, cwd=self.workdir, env=env)

    def wait_until(self, job, condition, timeout=rh.TIMEOUT):
        deadline = time.monotonic() + timeout
        while not condition():
            if job.process.poll() is not None:
                return False
            assert time.monotonic() < deadline, f"condition not met within {timeout} s: {job.result()}"
            time.sleep(0.01)
        return True

    def attempt(self, archive, kind, round_no):
        """Starts the next command and kills it at a `kind` moment. Returns where the kill landed,
        or None if the job finished first (then the round's campaign is complete)."""
        partial = Path(f"{archive}.partial")
        remaining = rh.CASES - (len(done_cases(archive)) if archive.exists() else 0)
        done_before = done_cases(archive) if archive.exists() else set()
        runs_before = sum(1 for k in rh.runs_table(archive)[0] if k) if archive.exists() else 0
        if kind == "create":
            assert not archive.exists(), "a creation kill needs a round without an archive"
            job = self.start(archive, f"create={PAUSE}")
            if not self.wait_until(job, partial.exists):
                return self.finished(job, kind)
            time.sleep(self.rng.uniform(0.0, 0.7 * PAUSE))
        elif kind == "finalise":
            job = self.start(archive, f"finalise={PAUSE}")
            # The master prints its CPU line when the last case is in; then come the aggregates and the pause.
            if not self.wait_until(job, lambda: job.seen("master CPU") is not None):
                return self.finished(job, kind)
            time.sleep(self.rng.uniform(0.05, 0.8 * PAUSE))
        else:
            widen = self.rng.choice(["", "", f"create={PAUSE}", f"finalise={PAUSE}"])
            job = self.start(archive, widen)
            # About how long this invocation takes: start-up, then its share of the cases.
            expected = self.reference_s * (START_SHARE + (1 - START_SHARE) * remaining / rh.CASES)
            moment = self.rng.uniform(0.05, expected)
            if not self.wait_until(job, lambda: time.monotonic() - job.started >= moment):
                return self.finished(job, kind)
        if job.process.poll() is not None:
            return self.finished(job, kind)
        at = time.monotonic() - job.started
        job.kill()
        assert job.process.returncode == -signal.SIGKILL, job.result()
        landed = self.classify(archive, partial, job, runs_before)
        self.kills[landed] += 1
        self.log.append(f"round {round_no}: {kind:8s} kill at {at:5.2f} s of {job.args[4]}"
                        f" -> {landed}")
        print(self.log[-1])
        self.check_nothing_lost(archive, partial, done_before, round_no)
        return landed

    def finished(self, job, kind):
        r = job.wait()
        self.missed += 1
        self.log.append(f"  {kind} kill missed: the job ended first with exit {r.code}")
        print(self.log[-1])
        assert r.code == rh.EXIT_DONE, r
        return None

    def classify(self, archive, partial, job, runs_before):
        """Where the kill landed, from the evidence left behind."""
        if not archive.exists():
            return "creation" if partial.exists() else "before creation"
        status, _ = rh.case_status(archive)
        kinds, codes, _ = rh.runs_table(archive)
        used_runs = sum(1 for k in kinds if k)
        if used_runs == runs_before:
            return "start-up (before its run row)"
        if not all(s in (rh.DONE, rh.FAILED) for s in status):
            return "while cases ran"
        if codes[used_runs - 1] != -1:
            return "closing (run recorded)"
        if job.seen("master CPU") is not None:
            return "final aggregation"
        return "after the last case"

    def check_nothing_lost(self, archive, partial, done_before, round_no):
        if not archive.exists():
            return
        assert not partial.exists(), f"both {archive} and its .partial exist after a kill"
        s = rh.status_json(archive, self.workdir)
        if s is None:
            self.lost.append((round_no, "all", "the archive of the killed job cannot be read"))
            pytest.fail(f"vibrobed status cannot read {archive} after a kill")
        now = done_cases(archive)
        for c in sorted(done_before - now):
            self.lost.append((round_no, c, "was done before the kill, is not after it"))
        for c in rh.case_rows_equal(archive, self.reference, sorted(now)):
            self.lost.append((round_no, c, "its committed row differs from the uninterrupted run"))
        assert not self.lost, f"data lost: {self.lost}"

    # ------------------------------------------------------------ a round: fresh archive to complete archive

    def round(self, round_no, kinds):
        """Kills at the given kinds of moment, in order, while the campaign is incomplete; then completes it."""
        archive = self.workdir / f"round{round_no}.h5"
        for kind in kinds:
            if self.attempt(archive, kind, round_no) is None:
                break  # the campaign completed before this kill could land
        else:
            job = self.start(archive, "")
            r = job.wait()
            assert r.code == rh.EXIT_DONE, r
        self.check_complete(archive)

    def check_complete(self, archive):
        status, reasons = rh.case_status(archive)
        assert list(status) == [rh.DONE] * rh.CASES, (list(status), reasons)
        ids, outcomes, _, _ = rh.used_attempts(archive)
        done = Counter(int(c) for c, o in zip(ids, outcomes) if o == rh.DONE)
        assert done == Counter(range(rh.CASES)), f"done attempts per case: {dict(done)}"
        others = sorted({int(o) for o in outcomes if o != rh.DONE})
        assert others in ([], [rh.INTERRUPTED]), f"attempt outcomes {list(outcomes)} (1 running, 4 superseded)"
        kinds, codes, end_times = rh.runs_table(archive)
        # A sweep killed before its run row (or during creation) leaves none: the first row may be a resume.
        assert set(kinds) <= {"sweep", "resume"} and "sweep" not in kinds[1:], kinds
        # Killed invocations keep -1 (or 0 if killed while closing, after recording it); the last one finished.
        assert codes[-1] == rh.EXIT_DONE and set(codes[:-1]) <= {-1, 0}, list(codes)
        assert np.isfinite(end_times[-1]), list(end_times)
        rh.assert_same_results(archive, self.reference)
        assert not Path(f"{archive}.partial").exists()

    def report(self):
        total = sum(self.kills.values())
        lines = [f"kills survived: {total} ({dict(self.kills)}), missed (job ended first): {self.missed}, "
                 f"invocations: {self.invocations}, data lost: {len(self.lost)}"]
        print("\n".join(lines))
        return total


def run_chaos(kills, reference, campaign, tmp_path, creation, final):
    """`kills` kills over rounds, at least `creation` of them landing during archive creation and `final`
    during final aggregation. A round: a creation kill (the round has no archive yet), random moments, then
    a final-aggregation kill (last, so that the random ones land while cases remain). A kill that misses
    (its job ended first) completes the round; the next round makes up for it."""
    chaos = Chaos(chaos_seed(), reference, campaign, tmp_path)
    for round_no in range(3 * kills + 3):
        left = kills - sum(chaos.kills.values())
        need_creation = chaos.kills["creation"] < creation
        need_final = chaos.kills["final aggregation"] < final
        if left <= 0 and not need_creation and not need_final:
            break
        kinds = ["create"] if need_creation or left > 2 else []
        closing = need_final or left - len(kinds) >= 2
        randoms = min(RANDOM_PER_ROUND, max(0, left - len(kinds) - closing))
        kinds += ["random"] * randoms + ["finalise"] * closing
        chaos.round(round_no, kinds)
    total = chaos.report()
    assert not chaos.lost
    return chaos, total


def test_short_chaos(reference, chaos_campaign, tmp_path):
    """3 kills: during creation, at a random moment, during final aggregation."""
    chaos, total = run_chaos(3, reference, chaos_campaign, tmp_path, creation=1, final=1)
    assert total >= 3, chaos.log
    assert chaos.kills["creation"] >= 1 and chaos.kills["final aggregation"] >= 1, chaos.log


@pytest.mark.long
def test_long_chaos(reference, chaos_campaign, tmp_path):
    kills = int(os.environ.get("VIBROBED_CHAOS_KILLS", "20"))
    chaos, total = run_chaos(kills, reference, chaos_campaign, tmp_path, creation=3, final=3)
    assert total >= kills, chaos.log
    assert chaos.kills["creation"] >= 3, chaos.log
    assert chaos.kills["final aggregation"] >= 3, chaos.log


# ---------------------------------------------------------------- one rank dies

@pytest.mark.long
@pytest.mark.parametrize("which", ["worker", "rank 0"])
def test_one_rank_killed_ends_the_job_and_resume_completes(which, reference, chaos_campaign, tmp_path):
    rng = random.Random(chaos_seed())
    archive = tmp_path / "one_rank.h5"
    job = rh.Job(rh.mpi_args(3, "sweep", chaos_campaign, "--out", archive), cwd=tmp_path)
    deadline = time.monotonic() + rh.TIMEOUT
    while True:  # some cases done, some still to go
        assert job.process.poll() is None, f"the job ended early: {job.wait()}"
        assert time.monotonic() < deadline
        s = rh.status_json(archive, tmp_path) if archive.exists() else None
        if s is not None and s["done"] >= 2:
            assert s["pending"] >= 1, f"the campaign got too far before the test could interrupt it: {s}"
            break
        time.sleep(0.05)
    done_before = done_cases(archive)
    ranks = rh.rank_pids(job.process.pid)
    assert sorted(ranks) == [0, 1, 2], ranks
    victim = rng.choice([1, 2]) if which == "worker" else 0
    os.kill(ranks[victim], signal.SIGKILL)
    print(f"killed rank {victim} (pid {ranks[victim]}) with {s['done']} cases done")
    # mpirun notices and takes the other ranks down: the job ends by itself.
    r = job.wait(timeout=120)
    assert r.code != rh.EXIT_DONE, r
    assert not rh.session_pids(job.process.pid)
    status, _ = rh.case_status(archive)
    assert done_before <= done_cases(archive), "cases done before the kill were lost"
    assert not rh.case_rows_equal(archive, reference, sorted(done_cases(archive)))
    assert running_or_pending(status), "the job was killed with cases to go, yet all are done"

    r = rh.vibrobed("resume", archive, cwd=tmp_path, ranks=3)
    assert r.code == rh.EXIT_DONE, r
    rh.assert_same_results(archive, reference)
    ids, outcomes, _, _ = rh.used_attempts(archive)
    done = Counter(int(c) for c, o in zip(ids, outcomes) if o == rh.DONE)
    assert done == Counter(range(rh.CASES)), dict(done)
    assert sorted({int(o) for o in outcomes if o != rh.DONE}) in ([], [rh.INTERRUPTED]), list(outcomes)


def running_or_pending(status):
    return any(s in (rh.PENDING, rh.RUNNING) for s in status)
