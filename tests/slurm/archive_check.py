"""Archive checks for the Slurm shell tests, on the comparison helpers of
tests/common/vibrobed_testlib.py (bitwise per column, attempt rows).

    archive_check.py compare ARCHIVE REFERENCE   every non-timing /cases column and every
                                                 /aggregates column bitwise equal
    archive_check.py hosts ARCHIVE               the worker hosts of the done cases, sorted
    archive_check.py attempts ARCHIVE            one done attempt per case, nothing else
                                                 but interrupted attempts
    archive_check.py runs ARCHIVE                kind:exit_code of each /runs row

Prints one line; exit 1 when the check fails.
"""

import sys

import h5py
import numpy as np
import vibrobed_testlib as lib  # tests/common, on PYTHONPATH (test_slurm_multinode.sh)


def compare(path, reference):
    got, want = lib.result_columns(path), lib.result_columns(reference)
    if sorted(got) != sorted(want):
        return False, f"different datasets: {sorted(set(got) ^ set(want))}"
    differing = lib.differing_columns(path, reference)
    if differing:
        return False, f"columns differ: {' '.join(differing)}"
    hashes = got["cases/state_hash"]
    return True, f"{len(hashes)} cases bitwise equal in {len(want)} columns (state hashes included)"


def hosts(path):
    status, _ = lib.case_status(path)
    with h5py.File(path, "r") as f:
        names = [h.split(b"\0")[0].decode() for h in f["cases/host"][()]]
    return True, " ".join(sorted({n for n, s in zip(names, status) if s == lib.DONE}))


def attempts(path):
    status, _ = lib.case_status(path)
    ids, outcomes, _, _ = lib.used_attempts(path)
    n = len(status)
    done = np.bincount(ids[outcomes == lib.DONE], minlength=n)
    lost = [c for c in range(n) if done[c] == 0]
    twice = [c for c in range(n) if done[c] > 1]
    other = sorted({int(o) for o in outcomes} - {lib.DONE, lib.INTERRUPTED})
    interrupted = int(np.sum(outcomes == lib.INTERRUPTED))
    text = (f"{n} cases, {int(np.sum(done == 1))} with exactly one done attempt, {interrupted} interrupted "
            f"attempt(s); without a done attempt: {lost}; done twice: {twice}; other outcomes: {other}")
    ok = not lost and not twice and not other and all(s == lib.DONE for s in status)
    return ok, text


def runs(path):
    kinds, codes, _ = lib.runs_table(path)
    return True, " ".join(f"{k}:{c}" for k, c in zip(kinds, codes) if k)


def main():
    commands = {"compare": compare, "hosts": hosts, "attempts": attempts, "runs": runs}
    if len(sys.argv) < 3 or sys.argv[1] not in commands:
        sys.exit(__doc__)
    ok, text = commands[sys.argv[1]](*sys.argv[2:])
    print(text)
    sys.exit(0 if ok else 1)


main()
