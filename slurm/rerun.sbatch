#!/bin/bash
# slurm/rerun.sbatch — rerun cases of an existing vibrobed archive as a Slurm batch job.
#
#   sbatch slurm/rerun.sbatch ARCHIVE --failed
#   sbatch slurm/rerun.sbatch ARCHIVE --case ID [ID...]
#   sbatch slurm/rerun.sbatch ARCHIVE --where 'gamma==7 && dc==18'
#
# Runs `vibrobed rerun ARCHIVE SELECTION` under mpirun (or srun): the selected cases
# are run again into the same archive (earlier attempts stay in /attempts, the run is
# a 'rerun' row of /runs) and the aggregates are recomputed.  If the job is signalled
# before its time limit (--signal=B:USR1@LEAD), vibrobed stops as in a sweep and exits
# 75; the job then requeues itself (or, with VIBROBED_CHAIN=1, submits a follow-up)
# and the next run continues with `vibrobed resume ARCHIVE` (not a second rerun).
#
# The launcher, binary and signal settings are those of slurm/campaign.sbatch:
# VIBROBED_BIN, VIBROBED_LAUNCHER (mpirun|srun), VIBROBED_RANKS, VIBROBED_LAUNCHER_ARGS,
# VIBROBED_SRUN_MPI, VIBROBED_SIGNAL_LEAD, VIBROBED_GRACE, VIBROBED_CHAIN,
# VIBROBED_MAX_RESTARTS, VIBROBED_SETUP, VIBROBED_SBATCH_SCRIPT.  See slurm/README.md.
#
# Exit status: vibrobed's (0 all done, 2 bad input or selection, 4 some cases failed);
# 0 after a successful requeue or chain submission; 75 if interrupted and not continued.
#
# --- edit for your cluster ----------------------------------------------------
#SBATCH --job-name=vibrobed-rerun
#SBATCH --ntasks=4
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=%x-%j.out
##SBATCH --partition=compute
##SBATCH --account=myproject
# ------------------------------------------------------------------------------

set -uo pipefail

SCRIPT_NAME=rerun.sbatch
JOB_ID=${SLURM_JOB_ID:-none}
RESTART=${SLURM_RESTART_COUNT:-0}
CHAIN_COUNT=${VIBROBED_CHAIN_COUNT:-0}

log() { printf '%s %s[job %s, restart %s]: %s\n' "$(date '+%F %T')" "$SCRIPT_NAME" "$JOB_ID" "$RESTART" "$*"; }
die() { log "error: $*"; exit "${2:-2}"; }

if [[ -n ${VIBROBED_SETUP:-} ]]; then
    # shellcheck disable=SC1090
    source "$VIBROBED_SETUP" || die "could not source VIBROBED_SETUP=$VIBROBED_SETUP"
fi
# Typical cluster setup (or put it into the VIBROBED_SETUP file):
# module load gcc/12 openmpi/4.1 hdf5/1.10-parallel

# ---------------------------------------------------------------- signals ---
STOP_SIGNAL=""
LAUNCHER_PID=""
# shellcheck disable=SC2317  # invoked by the traps
on_signal() {
    local sig=$1
    if [[ -z $STOP_SIGNAL ]]; then STOP_SIGNAL=$sig; fi
    if [[ -n $LAUNCHER_PID ]] && kill -0 "$LAUNCHER_PID" 2>/dev/null; then
        log "got SIG$sig: forwarding SIGUSR1 to the launcher (pid $LAUNCHER_PID); running cases get ${GRACE:-?} s"
        kill -USR1 "$LAUNCHER_PID" 2>/dev/null || true
    else
        log "got SIG$sig (vibrobed not running)"
    fi
}
trap 'on_signal USR1' USR1
trap 'on_signal TERM' TERM

# ------------------------------------------------------------------ input ---
usage="usage: sbatch slurm/rerun.sbatch ARCHIVE --failed | --case ID... | --where EXPR"
(($# >= 2)) || die "$usage"
SUBMIT_DIR=${SLURM_SUBMIT_DIR:-$PWD}
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s/%s\n' "$PWD" "$1" ;; esac; }
ARCHIVE=$(abspath "$1")
shift
SELECTION=("$@")
case ${SELECTION[0]} in
    --failed | --case | --where) ;;
    *) die "$usage" ;;
esac
[[ -e $ARCHIVE ]] || die "archive '$ARCHIVE' does not exist"

BIN=${VIBROBED_BIN:-$SUBMIT_DIR/build/src/app/vibrobed}
[[ -x $BIN ]] || die "vibrobed binary '$BIN' not found or not executable (set VIBROBED_BIN, or build with slurm/build_cluster.sh)"

# Set when this job has started the rerun: a restarted run then resumes instead.
MARKER=$ARCHIVE.rerun-job$JOB_ID

# ------------------------------------------------------ grace and launcher ---
slurm_seconds() {   # squeue's [D-]H:MM:SS, H:MM:SS, M:SS -> seconds; nothing for UNLIMITED etc.
    local t=$1 d=0 f
    [[ $t =~ ^[0-9:-]+$ ]] || return 0
    if [[ $t == *-* ]]; then d=${t%%-*}; t=${t#*-}; fi
    IFS=: read -r -a f <<<"$t"
    case ${#f[@]} in
        3) echo $((10#$d * 86400 + 10#${f[0]} * 3600 + 10#${f[1]} * 60 + 10#${f[2]})) ;;
        2) echo $((10#$d * 86400 + 10#${f[0]} * 60 + 10#${f[1]})) ;;
        1) echo $((10#$d * 86400 + 10#${f[0]} * 60)) ;;
    esac
}
signal_lead() {
    local spec=""
    if [[ -n ${VIBROBED_SIGNAL_LEAD:-} ]]; then echo "$VIBROBED_SIGNAL_LEAD"; return; fi
    if [[ -n ${SBATCH_SIGNAL:-} ]]; then
        spec=$SBATCH_SIGNAL
    else
        spec=$(sed -n 's/^#SBATCH[[:space:]]\{1,\}--signal=\([^[:space:]]*\).*/\1/p' "$0" 2>/dev/null | head -n1)
    fi
    if [[ $spec =~ @([0-9]+) ]]; then echo "${BASH_REMATCH[1]}"; else echo 120; fi
}
LEAD=$(signal_lead)
[[ $LEAD =~ ^[0-9]+$ ]] || die "bad signal lead '$LEAD' (VIBROBED_SIGNAL_LEAD)"
if [[ -n ${VIBROBED_GRACE:-} ]]; then
    GRACE=$VIBROBED_GRACE
else
    GRACE=$((LEAD * 3 / 4))
    ((GRACE > LEAD - 5)) && GRACE=$((LEAD - 5))
    ((GRACE < 0)) && GRACE=0
fi
TIME_LIMIT=$(squeue -h -j "$JOB_ID" -o '%l' 2>/dev/null | head -n1)
LIMIT_S=$(slurm_seconds "${TIME_LIMIT:-}")
if [[ -n $LIMIT_S ]] && ((LIMIT_S <= LEAD)); then
    log "warning: time limit ${TIME_LIMIT} is not longer than the signal lead ${LEAD} s: the job is signalled at once"
fi

NTASKS=${SLURM_NTASKS:-1}
RANKS=${VIBROBED_RANKS:-$((NTASKS + 1))}
LAUNCHER=${VIBROBED_LAUNCHER:-mpirun}
read -r -a EXTRA <<<"${VIBROBED_LAUNCHER_ARGS:-}"
case $LAUNCHER in
    mpirun)
        export OMPI_MCA_rmaps_base_oversubscribe=${OMPI_MCA_rmaps_base_oversubscribe:-1}
        LAUNCH=(mpirun -n "$RANKS" "${EXTRA[@]}")
        ;;
    srun)
        LAUNCH=(srun --mpi="${VIBROBED_SRUN_MPI:-pmix}" -n "$RANKS" --overcommit "${EXTRA[@]}")
        ;;
    *) die "VIBROBED_LAUNCHER must be mpirun or srun, not '$LAUNCHER'" ;;
esac

archive_state() {   # prints complete / incomplete / broken
    local json
    if ! json=$("$BIN" status "$ARCHIVE" --json 2>&1); then echo broken; return; fi
    case $json in
        *'"complete":true'*) echo complete ;;
        *'"complete":false'*) echo incomplete ;;
        *) echo broken ;;
    esac
}

log "archive $ARCHIVE, selection: ${SELECTION[*]}"
log "host $(hostname -s), $NTASKS task(s), $RANKS rank(s) via $LAUNCHER, time limit ${TIME_LIMIT:-?}, signal lead ${LEAD} s, grace ${GRACE} s, chain count $CHAIN_COUNT"
STATE=$(archive_state)
[[ $STATE != broken ]] || { "$BIN" status "$ARCHIVE" --json >&2; die "vibrobed status cannot read '$ARCHIVE'" 2; }

if [[ -e $MARKER || ${VIBROBED_RERUN_CONTINUE:-0} == 1 ]]; then
    # A restart (requeue) or follow-up (chain) of an interrupted rerun.
    if [[ $STATE == complete ]]; then
        log "the interrupted rerun has been completed already: nothing to run"
        rm -f "$MARKER"
        "$BIN" status "$ARCHIVE"
        exit 0
    fi
    CMD=(resume "$ARCHIVE")
    log "continuing the interrupted rerun"
else
    CMD=(rerun "$ARCHIVE" "${SELECTION[@]}")
    [[ $STATE == complete ]] || log "note: the archive is incomplete; cases not selected stay pending until a resume (a restart of this job resumes)"
fi
CMD+=(--grace "$GRACE")

if [[ -n $STOP_SIGNAL ]]; then
    RC=75
    log "signalled before the start: not launching"
else
    [[ ${CMD[0]} == rerun ]] && : >"$MARKER"
    log "${LAUNCH[*]} $BIN ${CMD[*]}"
    "${LAUNCH[@]}" "$BIN" "${CMD[@]}" &
    LAUNCHER_PID=$!
    while :; do
        wait "$LAUNCHER_PID"
        RC=$?
        kill -0 "$LAUNCHER_PID" 2>/dev/null || break
    done
    LAUNCHER_PID=""
    if ((RC != 0 && RC != 2 && RC != 4 && RC != 75)) && [[ $(archive_state) == incomplete ]]; then
        log "launcher exited $RC; the archive is incomplete: treating it as interrupted (75)"
        RC=75
    fi
fi

requeue_or_chain() {
    if ((RESTART + CHAIN_COUNT >= ${VIBROBED_MAX_RESTARTS:-20})); then
        log "not continuing: ${RESTART} restart(s) + ${CHAIN_COUNT} chained job(s) reached VIBROBED_MAX_RESTARTS=${VIBROBED_MAX_RESTARTS:-20}"
        return 1
    fi
    if [[ ${VIBROBED_CHAIN:-0} != 1 ]]; then
        log "requeueing job $JOB_ID (scontrol requeue); the next run resumes the archive"
        if scontrol requeue "$JOB_ID"; then return 0; fi
        log "scontrol requeue failed (job submitted without --requeue, or JobRequeue=0?): submitting a follow-up job instead"
    fi
    local script=${VIBROBED_SBATCH_SCRIPT:-}
    if [[ -z $script ]]; then
        script=$(scontrol show job "$JOB_ID" 2>/dev/null | sed -n 's/^[[:space:]]*Command=\([^[:space:]]*\).*/\1/p' | head -n1)
        [[ -r $script ]] || script=$SUBMIT_DIR/slurm/rerun.sbatch
    fi
    [[ -r $script ]] || { log "cannot find this script for the follow-up job (set VIBROBED_SBATCH_SCRIPT)"; return 1; }
    local args=(--parsable --dependency="afterany:$JOB_ID" --job-name="${SLURM_JOB_NAME:-vibrobed-rerun}"
        --ntasks="$NTASKS" --signal="B:USR1@$LEAD" --chdir="$PWD"
        --export="ALL,VIBROBED_CHAIN_COUNT=$((CHAIN_COUNT + 1)),VIBROBED_SIGNAL_LEAD=$LEAD,VIBROBED_RERUN_CONTINUE=1")
    [[ -n ${SLURM_JOB_NUM_NODES:-} ]] && args+=(--nodes="$SLURM_JOB_NUM_NODES")
    [[ -n $LIMIT_S ]] && args+=(--time="$(((LIMIT_S + 59) / 60))")
    [[ -n ${SLURM_JOB_PARTITION:-} ]] && args+=(--partition="$SLURM_JOB_PARTITION")
    [[ -n ${SLURM_JOB_ACCOUNT:-} && $SLURM_JOB_ACCOUNT != "(null)" ]] && args+=(--account="$SLURM_JOB_ACCOUNT")
    [[ -n ${SLURM_JOB_QOS:-} && $SLURM_JOB_QOS != "(null)" ]] && args+=(--qos="$SLURM_JOB_QOS")
    [[ -n ${SLURM_NTASKS_PER_NODE:-} ]] && args+=(--ntasks-per-node="$SLURM_NTASKS_PER_NODE")
    [[ -n ${SLURM_CPUS_PER_TASK:-} ]] && args+=(--cpus-per-task="$SLURM_CPUS_PER_TASK")
    [[ -n ${SLURM_MEM_PER_NODE:-} ]] && args+=(--mem="${SLURM_MEM_PER_NODE}M")
    [[ -n ${SLURM_MEM_PER_CPU:-} ]] && args+=(--mem-per-cpu="${SLURM_MEM_PER_CPU}M")
    local out
    out=$(scontrol show job "$JOB_ID" 2>/dev/null | sed -n 's/^[[:space:]]*StdOut=\(.*\)$/\1/p' | head -n1)
    [[ -n $out ]] && args+=(--output="$out" --open-mode=append)
    local next clean=()
    while read -r v; do [[ $v == SLURM_CONF ]] || clean+=(-u "$v"); done < <(compgen -e | grep '^SLURM_')
    if next=$(env "${clean[@]}" sbatch "${args[@]}" "$script" "$ARCHIVE" "${SELECTION[@]}"); then
        log "submitted follow-up job ${next%%;*} (afterany:$JOB_ID) to continue the rerun"
        rm -f "$MARKER"
        return 0
    fi
    log "sbatch of the follow-up job failed"
    return 1
}

case $RC in
    0) log "vibrobed exited 0: rerun complete, every case done" ;;
    4) log "vibrobed exited 4: rerun complete, some cases failed (see vibrobed status)" ;;
    2) log "vibrobed exited 2: bad input (archive or selection); nothing was changed" ;;
    75)
        log "vibrobed exited 75: interrupted${STOP_SIGNAL:+ by SIG$STOP_SIGNAL}, the archive is resumable"
        if [[ $STOP_SIGNAL == TERM ]]; then
            # The marker stays: if this is a requeue (preemption, scontrol requeue), the next run resumes.
            log "the job is being cancelled, requeued or killed: not continuing it here"
            log "continue with: VIBROBED_RERUN_CONTINUE=1 sbatch slurm/rerun.sbatch $ARCHIVE ${SELECTION[*]}"
            exit 75
        fi
        if requeue_or_chain; then exit 0; fi
        rm -f "$MARKER"
        log "continue with: VIBROBED_RERUN_CONTINUE=1 sbatch slurm/rerun.sbatch $ARCHIVE ${SELECTION[*]}"
        exit 75
        ;;
    *) log "vibrobed (via $LAUNCHER) exited $RC: unexpected error" ;;
esac
rm -f "$MARKER"
if ((RC == 0 || RC == 4)); then "$BIN" status "$ARCHIVE"; fi
exit "$RC"
