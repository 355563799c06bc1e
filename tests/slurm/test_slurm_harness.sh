#!/usr/bin/env bash
# tests/slurm/test_slurm_harness.sh — proves tools/slurm_local.sh: starts a
# private single-node Slurm, runs trivial jobs on it, stops it.
#
# Every check looks at what the job WROTE, never only at the job state: on
# this kind of machine a job can be reported COMPLETED without having run.
# Last line: "N passed, N failed"; exit status non-zero on any failure.
# Needs root (the harness runs the daemons as root).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
# shellcheck source=tests/slurm/slurm_test_lib.sh
source "$ROOT/tests/slurm/slurm_test_lib.sh"
slurm_test_init vbslurm-test   # WORK; DIR: the harness instance; OUT: what the jobs write

# ------------------------------------------------------------------ start ---
echo "== start (instance in $DIR)"
start_harness
if [[ ${SLURM_CONF:-} == "$DIR/slurm.conf" && -f $SLURM_CONF ]]; then
    pass "env prints SLURM_CONF"
else
    fail "env: SLURM_CONF='${SLURM_CONF:-}'"
fi

if "$HARNESS" start "$DIR" 2>&1 | grep -q 'already running'; then
    pass "second start is a no-op"
else
    fail "second start did not report 'already running'"
fi

NODE_STATE=$(sinfo -h -N -o '%T' | head -n1)
if [[ $NODE_STATE == idle ]]; then pass "node idle"; else fail "node state '$NODE_STATE'"; fi

# ------------------------------------------------------------ trivial job ---
echo "== trivial batch job"
t=$SECONDS
j=$(sbatch --parsable -J vb-trivial -D "$OUT" -o "$OUT/trivial.log" \
    --wrap "echo \"vibrobed-ok job=\$SLURM_JOB_ID host=\$(hostname -s)\" > '$OUT/trivial.txt'")
want="vibrobed-ok job=$j host=$(hostname -s)"
if wait_lines "$OUT/trivial.txt" 1 30 && [[ $(<"$OUT/trivial.txt") == "$want" ]]; then
    pass "trivial job $j wrote its file ($((SECONDS - t)) s)"
else
    fail "trivial job $j: expected '$want' in $OUT/trivial.txt"
    diagnose "$OUT/trivial.txt" "$OUT/trivial.log"
fi
wait_gone "$j" 20 || true
if grep -q "JobId=$j .*JobState=COMPLETED" "$DIR/log/jobcomp.log" 2>/dev/null; then
    pass "jobcomp/filetxt log records job $j"
else
    fail "job $j missing from $DIR/log/jobcomp.log"
fi

# ---------------------------------------------------------------- requeue ---
echo "== scontrol requeue of a running job"
t=$SECONDS
cat >"$OUT/requeue.sh" <<EOF
#!/bin/bash
echo "start restart=\${SLURM_RESTART_COUNT:-0} job=\$SLURM_JOB_ID" >> '$OUT/requeue.txt'
sleep 300 &
echo \$! >> '$OUT/requeue.pids'
wait
EOF
j=$(sbatch --parsable --requeue -J vb-requeue -D "$OUT" -o "$OUT/requeue.%j.log" --open-mode=append "$OUT/requeue.sh")
if ! wait_lines "$OUT/requeue.txt" 1 30; then
    fail "requeue job $j never started"
    diagnose "$OUT/requeue.txt" "$OUT/requeue.$j.log"
else
    sleep 1
    note "job $j running (state $(job_state "$j")), requeueing"
    scontrol requeue "$j"
    if wait_lines "$OUT/requeue.txt" 2 60; then
        lines=$(wc -l <"$OUT/requeue.txt")
        if [[ $lines -eq 2 ]] && sed -n 2p "$OUT/requeue.txt" | grep -q "restart=1 job=$j"; then
            pass "requeued job $j ran twice ($((SECONDS - t)) s)"
        else
            fail "requeue job $j: unexpected content"
            diagnose "$OUT/requeue.txt"
        fi
    else
        fail "requeued job $j did not start a second time within 60 s"
        diagnose "$OUT/requeue.txt" "$OUT/requeue.$j.log"
    fi
    # The first run's sleep must have been killed by the requeue.
    first_sleep=$(head -n1 "$OUT/requeue.pids" 2>/dev/null || true)
    if [[ -n $first_sleep ]] && ! kill -0 "$first_sleep" 2>/dev/null; then
        pass "first run's process (pid $first_sleep) was killed by the requeue"
    else
        fail "first run's process '${first_sleep}' still alive after requeue"
    fi
    scancel "$j" || true
    if wait_gone "$j" 30; then
        pass "cancelled job $j left the queue"
    else
        fail "job $j still in queue after scancel (state $(job_state "$j"))"
        diagnose
    fi
fi

# ------------------------------------------------------------- mpirun -n 2 ---
echo "== mpirun -n 2 inside sbatch -n 2"
t=$SECONDS
if command -v mpicc >/dev/null 2>&1; then
    cat >"$OUT/hello.c" <<'EOF'
#include <mpi.h>
#include <stdio.h>
int main(int argc, char **argv) {
    int rank, size, sum = 0;
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    MPI_Allreduce(&rank, &sum, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    printf("hello rank=%d size=%d sum=%d\n", rank, size, sum);
    MPI_Finalize();
    return 0;
}
EOF
    mpicc -O0 -o "$OUT/hello" "$OUT/hello.c"
    HELLO="'$OUT/hello'"
    WANT_SUM=" sum=1"
else
    note "mpicc not found: using python3 and OMPI_COMM_WORLD_* only"
    HELLO="python3 -c 'import os; e=os.environ; print(\"hello rank=%s size=%s\" % (e[\"OMPI_COMM_WORLD_RANK\"], e[\"OMPI_COMM_WORLD_SIZE\"]))'"
    WANT_SUM=""
fi
cat >"$OUT/mpi.sh" <<EOF
#!/bin/bash
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
echo "SLURM_NTASKS=\$SLURM_NTASKS"
mpirun -n 2 $HELLO > '$OUT/mpi.txt'
echo "mpirun exit=\$?"
EOF
j=$(sbatch --parsable -n 2 -J vb-mpi -D "$OUT" -o "$OUT/mpi.log" "$OUT/mpi.sh")
wait_gone "$j" 90 || true
if [[ -f $OUT/mpi.txt ]] &&
    grep -q "^hello rank=0 size=2${WANT_SUM}\$" "$OUT/mpi.txt" &&
    grep -q "^hello rank=1 size=2${WANT_SUM}\$" "$OUT/mpi.txt" &&
    grep -q '^mpirun exit=0$' "$OUT/mpi.log"; then
    pass "mpirun -n 2 in job $j: both ranks answered ($((SECONDS - t)) s)"
else
    fail "mpirun -n 2 in job $j"
    diagnose "$OUT/mpi.txt" "$OUT/mpi.log"
fi

# ------------------------------------------------------- --signal=B:USR1@N ---
echo "== --signal=B:USR1@50 with --time=1"
t=$SECONDS
cat >"$OUT/signal.sh" <<EOF
#!/bin/bash
child=
trap 'echo "got USR1 after \$((SECONDS))s" >> "$OUT/signal.txt"; [[ -n \$child ]] && kill \$child; exit 0' USR1
echo started >> '$OUT/signal.txt'
sleep 200 &
child=\$!
wait
echo "wait returned without a signal" >> '$OUT/signal.txt'
EOF
j=$(sbatch --parsable --time=1 --signal=B:USR1@50 -J vb-signal -D "$OUT" -o "$OUT/signal.log" "$OUT/signal.sh")
# sbatch(1): the signal may be sent up to 60 s early; observed here ~13 s
# after the start.  Without it the job would be killed at its 60 s limit.
if wait_lines "$OUT/signal.txt" 2 90 && grep -q '^got USR1' "$OUT/signal.txt"; then
    pass "job $j trapped USR1 before its time limit: $(grep '^got USR1' "$OUT/signal.txt") ($((SECONDS - t)) s)"
else
    fail "job $j did not get USR1"
    diagnose "$OUT/signal.txt" "$OUT/signal.log"
fi
wait_gone "$j" 30 || true

# ------------------------------------------------------------------- stop ---
echo "== stop"
sock_dir=$(cat "$DIR/munge-rundir" 2>/dev/null || true)
t=$SECONDS
if "$HARNESS" stop "$DIR"; then
    pass "harness stop ($((SECONDS - t)) s)"
else
    fail "harness stop"
fi
alive=""
for f in "$DIR"/run/*.pid; do
    [[ -s $f ]] && kill -0 "$(<"$f")" 2>/dev/null && alive+=" $f"
done
left=""
for d in /proc/[0-9]*; do
    if { tr '\0' '\n' <"$d/environ"; } 2>/dev/null | grep -qxF "VBM_SLURM_INSTANCE=$DIR"; then
        left+=" ${d#/proc/}"
    fi
done
if [[ -z $alive && -z $left ]]; then
    pass "no daemon or slurmstepd of the instance left"
else
    fail "still alive after stop:$alive$left"
fi
if [[ -n $sock_dir && ! -e $sock_dir ]]; then
    pass "munge socket dir $sock_dir removed"
else
    fail "munge socket dir '$sock_dir' not removed"
fi
if "$HARNESS" stop "$DIR" >/dev/null 2>&1; then
    pass "second stop is harmless"
else
    fail "second stop failed"
fi
