# tests/slurm/slurm_test_lib.sh — what the Slurm test scripts share, sourced by
# them: a private harness instance in a temporary directory, PASS/FAIL
# counters, diagnostics for a failed check, queue polling, and the exit trap
# that stops the daemons and prints "N passed, N failed".
#
#   source "$ROOT/tests/slurm/slurm_test_lib.sh"
#   slurm_test_init vbslurm-NAME      # sets WORK, DIR (the instance), OUT (job files)
#
# A script may define finish_hook (run first by the exit trap, e.g. to stop a
# background process). Needs ROOT set; HARNESS, if set before sourcing, picks the
# harness (default tools/slurm_local.sh, one node; tools/slurm_cluster.sh has
# three nodes in network namespaces and the same start/stop/env commands). Every check should look at what a job
# WROTE, never only at its state: on this kind of machine a job can be
# reported COMPLETED without having run.

HARNESS=${HARNESS:-$ROOT/tools/slurm_local.sh}
PASSED=0
FAILED=0
T0=$SECONDS

slurm_test_init() {   # slurm_test_init PREFIX
    WORK=$(mktemp -d "/tmp/$1.XXXXXX")
    DIR=$WORK/slurm
    OUT=$WORK/out
    mkdir -p "$OUT"
    chmod 0755 "$WORK" "$OUT"
    trap slurm_test_finish EXIT
    trap 'exit 130' INT TERM
}

pass() { PASSED=$((PASSED + 1)); echo "PASS: $*"; }
fail() { FAILED=$((FAILED + 1)); echo "FAIL: $*"; }
note() { echo "  ... $*"; }
check() {   # check DESCRIPTION COMMAND...: PASS if the command succeeds
    local what=$1
    shift
    if "$@"; then pass "$what"; else fail "$what"; fi
}

# What helps when a check fails: the jobs' own files, the queue, the node, the daemon logs.
diagnose() {   # diagnose [JOB_FILE...]
    local f
    for f in "$@"; do
        [[ -e $f ]] || { echo "  (no file $f)"; continue; }
        echo "  ----- $f (last 40 lines) -----"
        tail -n 40 "$f" | sed 's/^/  | /'
    done
    echo "  ----- squeue / sinfo -----"
    squeue -o '%.6i %.16j %.3t %.10M %.10l %R' 2>&1 | sed 's/^/  | /' || true
    sinfo -N -o '%N %T %E' 2>&1 | sed 's/^/  | /' || true
    for f in "$DIR"/log/slurmctld.log "$DIR"/log/slurmd*.log; do
        [[ -s $f ]] || continue
        echo "  ----- $f (last 15 lines) -----"
        tail -n 15 "$f" | sed 's/^/  | /'
    done
}

slurm_test_finish() {
    local rc=$?
    set +e
    trap - EXIT
    if ((rc != 0 && FAILED == 0)); then
        fail "test script aborted (exit $rc) before finishing its checks"
    fi
    if declare -F finish_hook >/dev/null; then finish_hook; fi
    "$HARNESS" stop "$DIR" >/dev/null 2>&1
    if ((FAILED == 0)); then
        rm -rf "$WORK"
    else
        echo "(kept $WORK for inspection)"
    fi
    echo "run time: $((SECONDS - T0)) s"
    echo "$PASSED passed, $FAILED failed"
    ((FAILED == 0))
    exit $?
}

# start_harness: start the instance in DIR (a failed start ends the script) and
# export its SLURM_CONF and PATH for the commands that follow.
start_harness() {
    local t=$SECONDS
    if "$HARNESS" start "$DIR"; then
        pass "harness start ($((SECONDS - t)) s)"
    else
        fail "harness start"
        exit 1
    fi
    eval "$("$HARNESS" env "$DIR")"
}

job_state() { squeue -h -j "$1" -o '%T' 2>/dev/null || true; }

# wait_gone JOB SECONDS: wait until the job has left the queue (or is finished).
wait_gone() {
    local j=$1 deadline=$((SECONDS + $2)) st
    while ((SECONDS < deadline)); do
        st=$(job_state "$j")
        [[ -z $st || $st == COMPLETED || $st == CANCELLED || $st == FAILED || $st == TIMEOUT ]] && return 0
        sleep 0.3
    done
    return 1
}

# wait_lines FILE N SECONDS: wait until FILE has at least N lines.
wait_lines() {
    local f=$1 n=$2 deadline=$((SECONDS + $3))
    while ((SECONDS < deadline)); do
        if [[ -f $f ]] && (($(wc -l <"$f") >= n)); then return 0; fi
        sleep 0.3
    done
    return 1
}

# wait_grep FILE REGEX SECONDS: wait until FILE has a line matching REGEX (grep -E).
wait_grep() {
    local f=$1 re=$2 deadline=$((SECONDS + $3))
    while ((SECONDS < deadline)); do
        [[ -f $f ]] && grep -Eq -- "$re" "$f" && return 0
        sleep 0.3
    done
    return 1
}

# wait_until SECONDS COMMAND...: wait until COMMAND succeeds (polled every 0.2 s).
wait_until() {
    local deadline=$((SECONDS + $1))
    shift
    while ((SECONDS < deadline)); do
        "$@" && return 0
        sleep 0.2
    done
    return 1
}
