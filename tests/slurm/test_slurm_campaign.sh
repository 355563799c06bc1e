#!/usr/bin/env bash
# tests/slurm/test_slurm_campaign.sh — slurm/campaign.sbatch and slurm/rerun.sbatch
# against a real single-node Slurm (tools/slurm_local.sh) in a temporary directory.
#
#   tests/slurm/test_slurm_campaign.sh [VIBROBED_BIN]
#
# The binary: the argument, else $VIBROBED_BIN, else build/src/app/vibrobed.
#   1. a tiny campaign (8 cases) with `sbatch -n 2`: complete archive; a second
#      submission on the complete archive runs nothing
#   2. a slower campaign with --time=1 and SBATCH_SIGNAL=B:USR1@50: Slurm's USR1
#      interrupts it mid-run, the job requeues itself and the next run resumes;
#      the results are bitwise equal to an uninterrupted mpirun run outside Slurm
#   3. VIBROBED_CHAIN=1 with the srun launcher: a USR1 (scancel --batch) stops it,
#      a dependent follow-up job resumes; bitwise equal to the archive of 1
#   4. a campaign with a forced failure: rerun.sbatch --failed is recorded and the
#      case still fails; rerun.sbatch --case on done cases reproduces them bitwise
#   5. rerun.sbatch --where 'gamma == 5' on the slow archive interrupted by USR1: requeued, the next run resumes (not
#      a second rerun); the cases are reproduced bitwise
# Checks look at what the jobs wrote (logs, archives), never only at job states.
# Last line: "N passed, N failed"; exit status non-zero on any failure. Needs root.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BIN=${1:-${VIBROBED_BIN:-$ROOT/build/src/app/vibrobed}}
PY=${VIBROBED_PYTHON:-/usr/bin/python3}  # ctest passes the interpreter CMake found
SCENE=$ROOT/campaigns/scenes/maeno1995.toml
CAMPAIGN_SBATCH=$ROOT/slurm/campaign.sbatch
RERUN_SBATCH=$ROOT/slurm/rerun.sbatch

# shellcheck source=tests/slurm/slurm_test_lib.sh
source "$ROOT/tests/slurm/slurm_test_lib.sh"
slurm_test_init vbslurm-campaign   # WORK; DIR: the harness instance; OUT: campaigns, archives and job logs
REF_PID=""   # the reference mpirun run in the background

finish_hook() {
    if [[ -n $REF_PID ]] && kill -0 "$REF_PID" 2>/dev/null; then kill "$REF_PID" 2>/dev/null; wait "$REF_PID" 2>/dev/null; fi
}

# status_field ARCHIVE KEY: a field of `vibrobed status --json`.
status_field() {
    "$BIN" status "$1" --json 2>/dev/null |
        "$PY" -c 'import json, sys; v = json.load(sys.stdin)[sys.argv[1]]; print(str(v).lower() if isinstance(v, bool) else v)' "$2" 2>/dev/null
}

# is_complete ARCHIVE DONE FAILED: status --json says complete with these counts.
is_complete() {
    [[ $(status_field "$1" complete) == true && $(status_field "$1" "done") == "$2" && $(status_field "$1" failed) == "$3" ]]
}

write_campaign() {   # write_campaign FILE NAME PERIODS GAMMAS REPLICAS [EXTRA]
    cat >"$1" <<EOF
[campaign]
name = "$2"
scene = "$SCENE"
replicas = $5
seed = 20260101

[set]
"run.periods" = $3
"run.transient_periods" = 1
"init.drag_time" = 10.0
"init.free_settle_time" = 5.0
"init.preshake_periods" = 0

[axes]
"drive.gamma" = $4
"tube.dc" = [30.0, 18.0]
${6:-}
EOF
}

# h5tool: archive inspection with h5py.
cat >"$WORK/h5tool.py" <<'EOF'
import sys
import h5py
import numpy as np

# /cases columns that legitimately differ between two runs of the same case:
# the shared test library's list (tests/common, on PYTHONPATH via h5()).
from vibrobed_testlib import TIMING_COLUMNS as TIMING


def rows(f, name, ids):
    d = f["cases/" + name][...]
    return d if ids is None else d[ids]


def compare(a, b, ids, columns):
    """Bitwise comparison of /cases columns (all non-timing ones if columns is None)."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        if columns is None:
            columns = sorted(k for k in fa["cases"] if k not in TIMING)
        bad = []
        for c in columns:
            x, y = rows(fa, c, ids), rows(fb, c, ids)
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                bad.append(c)
        return bad


def main():
    cmd = sys.argv[1]
    if cmd in ("compare", "compare-all"):
        a, b = sys.argv[2], sys.argv[3]
        ids = [int(x) for x in sys.argv[4:]] or None
        columns = ["state_hash", "delta_z", "I"] if cmd == "compare" else None
        bad = compare(a, b, ids, columns)
        with h5py.File(a, "r") as fa:
            n = len(fa["cases/state_hash"]) if ids is None else len(ids)
        if bad:
            print("differ in: " + " ".join(bad))
            sys.exit(1)
        print("%d case(s) equal in %s" % (n, "state_hash, delta_z, I" if columns else "all non-timing columns"))
    elif cmd == "attempts":   # attempts ARCHIVE CASE: the outcomes of the case's attempts, in row order
        with h5py.File(sys.argv[2], "r") as f:
            ids, out = f["attempts/case_id"][...], f["attempts/outcome"][...]
            print(" ".join(str(o) for i, o in zip(ids, out) if i == int(sys.argv[3])))
    elif cmd == "interrupted":  # interrupted ARCHIVE: how many attempts were cut off (outcome 0)
        with h5py.File(sys.argv[2], "r") as f:
            ids, out = f["attempts/case_id"][...], f["attempts/outcome"][...]
            print(int(np.sum((ids >= 0) & (out == 0))))
    elif cmd == "runs":       # runs ARCHIVE: kind:exit_code of each /runs row
        with h5py.File(sys.argv[2], "r") as f:
            kinds = [k.decode().rstrip("\0") for k in f["runs/kind"][...]]
            codes = f["runs/exit_code"][...]
            print(" ".join("%s:%d" % (k, c) for k, c in zip(kinds, codes) if k))
    elif cmd == "status":     # status ARCHIVE CASE: the case's status (0 pending .. 3 failed)
        with h5py.File(sys.argv[2], "r") as f:
            print(int(f["cases/status"][int(sys.argv[3])]))
    else:
        sys.exit("unknown command " + cmd)


main()
EOF
h5() { PYTHONPATH="$ROOT/tests/common${PYTHONPATH:+:$PYTHONPATH}" "$PY" "$WORK/h5tool.py" "$@"; }

# ------------------------------------------------------------ preconditions ---
echo "== preconditions"
if [[ -x $BIN ]]; then
    pass "vibrobed binary $BIN"
else
    fail "vibrobed binary '$BIN' not found (pass it as argument or VIBROBED_BIN)"
    exit 1
fi
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
if "$PY" -c 'import h5py' 2>/dev/null; then pass "$PY has h5py"; else fail "$PY cannot import h5py"; exit 1; fi
for f in "$CAMPAIGN_SBATCH" "$RERUN_SBATCH"; do
    if bash -n "$f"; then pass "bash -n $(basename "$f")"; else fail "bash -n $f"; fi
done

# The MPI settings of this machine (root, oversubscription, loopback only), as a
# user who follows the README has them; sbatch copies them into the jobs, and
# the job scripts clear them. The test cluster's own settings come from a site
# setup file: its jobs run as root, and its one node is 127.0.0.1.
# shellcheck source=/dev/null
source "$ROOT/tools/env.sh"
export VIBROBED_BIN=$BIN
unset VIBROBED_CHAIN VIBROBED_LAUNCHER VIBROBED_RANKS VIBROBED_GRACE VIBROBED_SIGNAL_LEAD SBATCH_SIGNAL \
    VIBROBED_LAUNCHER_ARGS VIBROBED_CHAIN_COUNT VIBROBED_RERUN_CONTINUE VIBROBED_JOB_LIB 2>/dev/null || true
cat >"$OUT/site.sh" <<'EOF'
# Site setup of the single-node test cluster (VIBROBED_SETUP).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
EOF
export VIBROBED_SETUP=$OUT/site.sh

# ------------------------------------------------------------------ start ---
echo "== start Slurm (instance in $DIR)"
start_harness
cd "$OUT"

# ------------------------------------------------------- 1. tiny campaign ---
echo "== 1. tiny campaign, sbatch -n 2 (mpirun, 3 ranks)"
write_campaign "$OUT/tiny.toml" tiny 4.0 "[5.0, 7.0]" 2
t=$SECONDS
j=$(sbatch --parsable -n 2 -J vb-tiny -o "$OUT/tiny.log" "$CAMPAIGN_SBATCH" tiny.toml tiny.h5)
if wait_grep "$OUT/tiny.log" 'vibrobed exited [0-9]+' 120; then
    wait_gone "$j" 30 || true
    check "tiny campaign job $j: log says 'vibrobed exited 0' ($((SECONDS - t)) s)" grep -q 'vibrobed exited 0: campaign complete' "$OUT/tiny.log"
    check "tiny: archive absent -> sweep with 3 ranks via mpirun" \
        grep -q 'archive is absent: mpirun -n 3 .* sweep .*tiny.toml --out .*tiny.h5 --grace 90' "$OUT/tiny.log"
    check "tiny: grace 90 s derived from the script's --signal=B:USR1@120" grep -q 'signal lead 120 s, grace 90 s' "$OUT/tiny.log"
    check "tiny: the job cleared tools/env.sh's settings copied by sbatch" \
        grep -q 'cleared workstation-only settings .*OMPI_ALLOW_RUN_AS_ROOT .*OMPI_MCA_rmaps_base_oversubscribe .*OMPI_MCA_btl_tcp_if_include=lo' "$OUT/tiny.log"
    check "tiny: vibrobed status --json: complete, 8 done, 0 failed" is_complete "$OUT/tiny.h5" 8 0
else
    fail "tiny campaign job $j did not finish within 120 s"
    diagnose "$OUT/tiny.log"
fi

echo "== 1b. the same submission on the complete archive"
j=$(sbatch --parsable -n 2 -J vb-tiny -o "$OUT/tiny-again.log" "$CAMPAIGN_SBATCH" tiny.toml tiny.h5)
if wait_grep "$OUT/tiny-again.log" 'nothing to run' 60 && wait_grep "$OUT/tiny-again.log" 'progress 8 done' 20; then
    pass "job $j on the complete archive runs nothing and prints the status"
else
    fail "job $j on the complete archive"
    diagnose "$OUT/tiny-again.log"
fi
wait_gone "$j" 30 || true
check "tiny: archive still has a single sweep row" [ "$(h5 runs "$OUT/tiny.h5")" == "sweep:0" ]

# ------------------------------------- 2. time limit, USR1, self-requeue ---
echo "== 2. --time=1, SBATCH_SIGNAL=B:USR1@50: interrupted, requeued, resumed (sbatch -n 1)"
# 12 cases of 60 periods on one worker (about a minute alone with the optimised
# core; 14 periods finished before the signal came): the signal (10-20 s after
# the start) lands mid-run. The reference run outside Slurm takes the other core.
write_campaign "$OUT/slow.toml" slow 60.0 "[5.0, 6.0, 7.0]" 2
t=$SECONDS
j=$(SBATCH_SIGNAL=B:USR1@50 sbatch --parsable -n 1 --time=1 -J vb-slow -o "$OUT/slow.log" "$CAMPAIGN_SBATCH" slow.toml slow.h5)
# The uninterrupted reference, outside Slurm, meanwhile (1 worker: the job has the other core).
(mpirun -n 2 "$BIN" sweep "$OUT/slow.toml" --out "$OUT/slow-ref.h5" >"$OUT/slow-ref.log" 2>&1) &
REF_PID=$!
if wait_grep "$OUT/slow.log" 'requeueing job|vibrobed exited' 120; then
    # The resumed run must not be signalled again: give the job 10 minutes.
    scontrol update JobId="$j" TimeLimit=10 || note "scontrol update TimeLimit failed"
    note "first run ended after $((SECONDS - t)) s: $(grep -E 'got SIGUSR1|vibrobed exited' "$OUT/slow.log" | head -n2 | sed 's/^.*]: //' | tr '\n' ' ')"
else
    fail "slow job $j: neither interrupted nor finished within 120 s"
    diagnose "$OUT/slow.log"
fi
if wait_grep "$OUT/slow.log" 'restart [1-9]\]: vibrobed exited [0-9]+' 300; then
    wait_gone "$j" 30 || true
    pass "slow job $j finished after a requeue ($((SECONDS - t)) s)"
else
    fail "slow job $j: no finished restarted run within 300 s"
    diagnose "$OUT/slow.log"
fi
check "slow: lead 50 s from SBATCH_SIGNAL, grace 37 s" grep -q 'restart 0\]: .*signal lead 50 s, grace 37 s' "$OUT/slow.log"
check "slow: the batch shell got SIGUSR1 and forwarded it" grep -q 'restart 0\]: got SIGUSR1: forwarding SIGUSR1 to the launcher' "$OUT/slow.log"
check "slow: vibrobed reported the stop signal" grep -q 'vibrobed: stop signal 10' "$OUT/slow.log"
check "slow: exit 75 -> scontrol requeue" grep -Eq 'restart 0\]: vibrobed exited 75: interrupted by SIGUSR1' "$OUT/slow.log"
check "slow: log records the requeue" grep -q 'restart 0\]: requeueing job' "$OUT/slow.log"
check "slow: restart 1 resumes the incomplete archive" grep -q 'restart 1\]: archive is incomplete: mpirun -n 2 .* resume .*slow.h5 --grace 37' "$OUT/slow.log"
check "slow: restart 1 completes it" grep -q 'restart 1\]: vibrobed exited 0: campaign complete' "$OUT/slow.log"
first=$(grep -m1 -Eo 'vibrobed: finished: [0-9]+/12 done' "$OUT/slow.log" | grep -Eo '[0-9]+/' | tr -d / || true)
if [[ -n $first ]] && ((first > 0 && first < 12)); then
    pass "slow: the interruption landed mid-run ($first of 12 cases done before it)"
elif [[ $first == 0 ]]; then
    note "the signal came before the first case finished (no case done in the first run)"
else
    fail "slow: could not tell how many cases the first run finished ('$first')"
fi
check "slow: vibrobed status --json: complete, 12 done" is_complete "$OUT/slow.h5" 12 0
check "slow: /runs is sweep:75 resume:0" [ "$(h5 runs "$OUT/slow.h5")" == "sweep:75 resume:0" ]
if wait "$REF_PID"; then
    pass "reference run (mpirun -n 2 outside Slurm)"
else
    fail "reference run failed"
    diagnose "$OUT/slow-ref.log"
fi
REF_PID=""
if r=$(h5 compare "$OUT/slow.h5" "$OUT/slow-ref.h5"); then
    pass "slow: requeued archive bitwise equal to the uninterrupted run: $r"
else
    fail "slow: requeued archive differs from the uninterrupted run: $r"
fi
if r=$(h5 compare-all "$OUT/slow.h5" "$OUT/slow-ref.h5"); then pass "slow: $r"; else fail "slow: $r"; fi

# ---------------------------------------------- 3. chain + srun launcher ---
echo "== 3. VIBROBED_CHAIN=1, srun --mpi=pmix, VIBROBED_GRACE=0: USR1 -> follow-up job (sbatch -n 1)"
# Grace 0: the case in flight is cut off at once and redone by the follow-up job.
# The tiny grid with 24-period cases (about 2 s each on one worker): the signal,
# sent once the first case is done, must find cases left however fast the core
# is (the 4-period tiny campaign once finished before the signal arrived). The
# uninterrupted reference runs outside Slurm meanwhile, on the other core.
write_campaign "$OUT/chain.toml" chain 24.0 "[5.0, 7.0]" 2
(mpirun -n 2 "$BIN" sweep "$OUT/chain.toml" --out "$OUT/chain-ref.h5" >"$OUT/chain-ref.log" 2>&1) &
REF_PID=$!
t=$SECONDS
j=$(VIBROBED_CHAIN=1 VIBROBED_LAUNCHER=srun VIBROBED_GRACE=0 sbatch --parsable -n 1 --time=5 -J vb-chain -o "$OUT/chain.log" \
    "$CAMPAIGN_SBATCH" chain.toml chain.h5)
if wait_grep "$OUT/chain.log" 'vibrobed: [1-7]/8 done' 90; then
    scancel --batch --signal=USR1 "$j"
    note "sent USR1 to the batch shell of job $j after $((SECONDS - t)) s"
else
    fail "chain job $j: no progress within 90 s"
    diagnose "$OUT/chain.log"
fi
next=""
if wait_grep "$OUT/chain.log" 'submitted follow-up job [0-9]+' 60; then
    next=$(grep -Eo 'submitted follow-up job [0-9]+' "$OUT/chain.log" | head -n1 | grep -Eo '[0-9]+$')
    pass "chain: job $j exited 75 and submitted follow-up job $next"
else
    fail "chain: no follow-up job submitted"
    diagnose "$OUT/chain.log"
fi
if [[ -n $next ]] && wait_grep "$OUT/chain.log" "job $next, restart 0\]: vibrobed exited [0-9]+" 120; then
    wait_gone "$next" 30 || true
    pass "chain: follow-up job $next finished ($((SECONDS - t)) s)"
    check "chain: the follow-up job resumed via srun" \
        grep -q "job $next, restart 0\]: archive is incomplete: srun --mpi=pmix -n 2 --overcommit .* resume .*chain.h5" "$OUT/chain.log"
    check "chain: the follow-up job completed it" grep -q "job $next, restart 0\]: vibrobed exited 0" "$OUT/chain.log"
    check "chain: the follow-up job counts one link" grep -q "job $next, restart 0\]: .*chain count 1" "$OUT/chain.log"
else
    fail "chain: follow-up job '$next' did not finish"
    diagnose "$OUT/chain.log"
fi
check "chain: first job's vibrobed exited 75 after the USR1" grep -q "job $j, restart 0\]: vibrobed exited 75: interrupted by SIGUSR1" "$OUT/chain.log"
check "chain: vibrobed status --json: complete, 8 done" is_complete "$OUT/chain.h5" 8 0
check "chain: /runs is sweep:75 resume:0" [ "$(h5 runs "$OUT/chain.h5")" == "sweep:75 resume:0" ]
check "chain: grace 0 from VIBROBED_GRACE" grep -q "job $j, restart 0\]: .*grace 0 s" "$OUT/chain.log"
n=$(h5 interrupted "$OUT/chain.h5" || echo error)
check "chain: the case in flight was cut off and redone ($n interrupted attempt(s))" [ "$n" == 1 ]
if wait "$REF_PID"; then
    pass "chain: reference run (mpirun -n 2 outside Slurm)"
else
    fail "chain: reference run failed"
    diagnose "$OUT/chain-ref.log"
fi
REF_PID=""
if r=$(h5 compare "$OUT/chain.h5" "$OUT/chain-ref.h5"); then
    pass "chain: bitwise equal to the uninterrupted run: $r"
else
    fail "chain: differs from the uninterrupted run: $r"
fi

# --------------------------------------------- 4. forced failure, reruns ---
echo "== 4. forced failure (dt 0.05 at gamma 7, dc 18), rerun.sbatch --failed and --case"
write_campaign "$OUT/fail.toml" tiny 4.0 "[5.0, 7.0]" 2 '
[[override]]
where = { "drive.gamma" = 7.0, "tube.dc" = 18.0 }
set = { "run.dt" = 0.05 }'
t=$SECONDS
j=$(sbatch --parsable -n 2 -J vb-fail -o "$OUT/fail.log" "$CAMPAIGN_SBATCH" fail.toml fail.h5)
if wait_grep "$OUT/fail.log" 'vibrobed exited [0-9]+' 120; then
    wait_gone "$j" 30 || true
    check "fail: campaign job $j exited 4 (done with failed cases) ($((SECONDS - t)) s)" grep -q 'vibrobed exited 4: campaign complete, some cases failed' "$OUT/fail.log"
else
    fail "fail: campaign job $j did not finish"
    diagnose "$OUT/fail.log"
fi
check "fail: status: complete, 6 done, 2 failed" is_complete "$OUT/fail.h5" 6 2
check "fail: cases 6 and 7 failed" [ "$(h5 status "$OUT/fail.h5" 6)$(h5 status "$OUT/fail.h5" 7)" == 33 ]
if r=$(h5 compare "$OUT/fail.h5" "$OUT/tiny.h5" 0 1 2 3 4 5); then
    pass "fail: cases 0-5 bitwise equal to the tiny archive: $r"
else
    fail "fail: cases 0-5 differ from the tiny archive: $r"
fi
cp "$OUT/fail.h5" "$OUT/fail-before-rerun.h5"

t=$SECONDS
j=$(sbatch --parsable -n 2 -J vb-rerun -o "$OUT/rerun-failed.log" "$RERUN_SBATCH" fail.h5 --failed)
if wait_grep "$OUT/rerun-failed.log" 'vibrobed exited [0-9]+' 120; then
    wait_gone "$j" 30 || true
    check "rerun --failed: job $j ran 'vibrobed rerun ... --failed' and exited 4 ($((SECONDS - t)) s)" \
        grep -q 'vibrobed exited 4' "$OUT/rerun-failed.log"
    check "rerun --failed: the log shows the rerun command" grep -q 'mpirun -n 3 .* rerun .*fail.h5 --failed --grace 90' "$OUT/rerun-failed.log"
else
    fail "rerun --failed: job $j did not finish"
    diagnose "$OUT/rerun-failed.log"
fi
check "rerun --failed: case 6 has two attempts, both failed" [ "$(h5 attempts "$OUT/fail.h5" 6)" == "3 3" ]
check "rerun --failed: case 7 has two attempts, both failed" [ "$(h5 attempts "$OUT/fail.h5" 7)" == "3 3" ]
check "rerun --failed: case 0 untouched (one attempt)" [ "$(h5 attempts "$OUT/fail.h5" 0)" == "2" ]
check "rerun --failed: /runs is sweep:4 rerun:4" [ "$(h5 runs "$OUT/fail.h5")" == "sweep:4 rerun:4" ]
check "rerun --failed: still 6 done, 2 failed (the override still applies)" is_complete "$OUT/fail.h5" 6 2
check "rerun --failed: no marker file left" [ -z "$(compgen -G "$OUT/fail.h5.rerun-job*" || true)" ]

t=$SECONDS
j=$(sbatch --parsable -n 2 -J vb-rerun -o "$OUT/rerun-case.log" "$RERUN_SBATCH" fail.h5 --case 0 5)
if wait_grep "$OUT/rerun-case.log" 'vibrobed exited [0-9]+' 120; then
    wait_gone "$j" 30 || true
    check "rerun --case 0 5: job $j exited 4 (the archive still has failed cases) ($((SECONDS - t)) s)" \
        grep -q 'vibrobed exited 4' "$OUT/rerun-case.log"
else
    fail "rerun --case: job $j did not finish"
    diagnose "$OUT/rerun-case.log"
fi
check "rerun --case: case 0 attempts: superseded, done" [ "$(h5 attempts "$OUT/fail.h5" 0)" == "4 2" ]
check "rerun --case: case 5 attempts: superseded, done" [ "$(h5 attempts "$OUT/fail.h5" 5)" == "4 2" ]
check "rerun --case: /runs is sweep:4 rerun:4 rerun:4" [ "$(h5 runs "$OUT/fail.h5")" == "sweep:4 rerun:4 rerun:4" ]
if r=$(h5 compare-all "$OUT/fail.h5" "$OUT/fail-before-rerun.h5" 0 5); then
    pass "rerun --case: cases 0 and 5 reproduced bitwise: $r"
else
    fail "rerun --case: cases 0 and 5 not reproduced: $r"
fi
check "rerun --case: status still 6 done, 2 failed" is_complete "$OUT/fail.h5" 6 2

# ------------------------------------ 5. interrupted rerun, requeue, resume ---
echo "== 5. rerun.sbatch --where 'gamma == 5' interrupted by USR1: requeued, resumed (sbatch -n 1)"
# The slow archive of part 2: its 4 cases at gamma 5 take several seconds each,
# so a signal sent after the first one is done always finds cases left.
cp "$OUT/slow.h5" "$OUT/slow-before-rerun.h5"
t=$SECONDS
j=$(sbatch --parsable -n 1 -J vb-rerun -o "$OUT/rerun-where.log" "$RERUN_SBATCH" slow.h5 --where 'gamma == 5')
if wait_grep "$OUT/rerun-where.log" 'vibrobed: [1-2]/4 done' 120; then
    scancel --batch --signal=USR1 "$j"
    note "sent USR1 to the batch shell of job $j after $((SECONDS - t)) s"
else
    fail "rerun --where: job $j made no progress within 120 s"
    diagnose "$OUT/rerun-where.log"
fi
if wait_grep "$OUT/rerun-where.log" 'restart [1-9]\]: vibrobed exited [0-9]+' 180; then
    wait_gone "$j" 30 || true
    pass "rerun --where: job $j finished after a requeue ($((SECONDS - t)) s)"
else
    fail "rerun --where: job $j has no finished restarted run"
    diagnose "$OUT/rerun-where.log"
fi
check "rerun --where: first run ran the rerun and exited 75" grep -q 'restart 0\]: vibrobed exited 75: interrupted by SIGUSR1' "$OUT/rerun-where.log"
check "rerun --where: the rerun command kept the expression" grep -q "restart 0\]: mpirun -n 2 .* rerun .*slow.h5 --where gamma == 5 --grace 90" "$OUT/rerun-where.log"
check "rerun --where: restart 1 continued with resume, not a second rerun" \
    grep -q 'restart 1\]: mpirun -n 2 .* resume .*slow.h5 --grace 90' "$OUT/rerun-where.log"
check "rerun --where: restart 1 exited 0" grep -q 'restart 1\]: vibrobed exited 0' "$OUT/rerun-where.log"
check "rerun --where: /runs ends with rerun:75 resume:0" [ "$(h5 runs "$OUT/slow.h5")" == "sweep:75 resume:0 rerun:75 resume:0" ]
check "rerun --where: status 12 done" is_complete "$OUT/slow.h5" 12 0
check "rerun --where: no marker file left" [ -z "$(compgen -G "$OUT/slow.h5.rerun-job*" || true)" ]
if r=$(h5 compare-all "$OUT/slow.h5" "$OUT/slow-before-rerun.h5"); then
    pass "rerun --where: every case reproduced bitwise: $r"
else
    fail "rerun --where: cases not reproduced: $r"
fi

# ------------------------------------------------------------------- stop ---
echo "== stop"
cd "$WORK"
t=$SECONDS
if "$HARNESS" stop "$DIR"; then pass "harness stop ($((SECONDS - t)) s)"; else fail "harness stop"; fi
