#!/bin/bash
# slurm/campaign.sbatch — run (or continue) a vibrobed campaign as a Slurm batch job.
#
#   sbatch slurm/campaign.sbatch CAMPAIGN [ARCHIVE]
#
# Inside the allocation:
#   ARCHIVE absent               -> vibrobed sweep CAMPAIGN --out ARCHIVE
#   ARCHIVE present, incomplete  -> vibrobed resume ARCHIVE
#   ARCHIVE present, complete    -> vibrobed status ARCHIVE (nothing to run)
# Before the time limit Slurm sends SIGUSR1 to this shell (--signal=B:USR1@LEAD);
# the trap forwards it to the launcher, vibrobed lets running cases finish for
# --grace seconds, writes the archive and exits 75.  The job then requeues itself
# (scontrol requeue), or with VIBROBED_CHAIN=1 submits a dependent follow-up job;
# either way the next run resumes.  See slurm/README.md.
#
# ARCHIVE defaults to the campaign's [campaign] output (NAME.h5), relative to the
# submit directory.  Relative paths are relative to the submit directory.
#
# Environment (all optional):
#   VIBROBED_BIN           vibrobed binary (default: $SLURM_SUBMIT_DIR/build/src/app/vibrobed)
#   VIBROBED_LAUNCHER      mpirun (default) or srun
#   VIBROBED_RANKS         MPI ranks (default: SLURM_NTASKS + 1: a master that mostly
#                          sleeps plus one worker per task; oversubscribed)
#   VIBROBED_LAUNCHER_ARGS extra arguments for mpirun / srun (word-split)
#   VIBROBED_SRUN_MPI      srun --mpi= plugin (default pmix)
#   VIBROBED_SIGNAL_LEAD   seconds between the signal and the time limit (default: the @N of
#                          SBATCH_SIGNAL, else of the #SBATCH --signal line below, else 120)
#   VIBROBED_GRACE         vibrobed --grace in seconds (default: 3/4 of the lead, at most lead-5)
#   VIBROBED_CHAIN         1: on interruption submit a follow-up job instead of requeueing
#   VIBROBED_MAX_RESTARTS  stop requeueing/chaining after this many restarts (default 20)
#   VIBROBED_SETUP         a file sourced before anything else (module loads, MPI settings)
#   VIBROBED_SBATCH_SCRIPT path of this script, for VIBROBED_CHAIN (default: from scontrol)
#
# Exit status: vibrobed's (0 done, 2 bad input, 4 done with failed cases); 0 after a
# successful requeue or chain submission; 75 if the campaign is interrupted and could
# not be requeued or chained (continue it with another sbatch of this script).
#
# --- edit for your cluster ----------------------------------------------------
#SBATCH --job-name=vibrobed
#SBATCH --ntasks=8
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=%x-%j.out
##SBATCH --partition=compute
##SBATCH --account=myproject
# ------------------------------------------------------------------------------

set -uo pipefail

SCRIPT_NAME=campaign.sbatch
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
(($# >= 1 && $# <= 2)) || die "usage: sbatch slurm/campaign.sbatch CAMPAIGN [ARCHIVE]"
SUBMIT_DIR=${SLURM_SUBMIT_DIR:-$PWD}
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s/%s\n' "$PWD" "$1" ;; esac; }

CAMPAIGN=$(abspath "$1")
[[ -r $CAMPAIGN ]] || die "campaign file '$1' not readable (cwd $PWD)"

# The archive: the argument, else the campaign's `output`, else its name, else the file stem.
campaign_key() {   # campaign_key KEY: the string value of KEY in the [campaign] table
    awk -v key="$1" '
        /^[[:space:]]*\[/ { sect = $0; gsub(/[[:space:]]/, "", sect); next }
        sect == "[campaign]" {
            line = $0; sub(/#.*/, "", line)
            if (match(line, "^[[:space:]]*\"?" key "\"?[[:space:]]*=[[:space:]]*\"[^\"]*\"")) {
                v = substr(line, RSTART, RLENGTH); sub(/^[^=]*=[[:space:]]*"/, "", v); sub(/"$/, "", v)
                print v; exit
            }
        }' "$CAMPAIGN"
}
if (($# == 2)); then
    ARCHIVE=$(abspath "$2")
else
    out=$(campaign_key output)
    if [[ -z $out ]]; then
        name=$(campaign_key name)
        [[ -n $name ]] || { name=$(basename "$CAMPAIGN"); name=${name%.toml}; }
        out=$name.h5
    fi
    ARCHIVE=$(abspath "$out")
fi

BIN=${VIBROBED_BIN:-$SUBMIT_DIR/build/src/app/vibrobed}
[[ -x $BIN ]] || die "vibrobed binary '$BIN' not found or not executable (set VIBROBED_BIN, or build with slurm/build_cluster.sh)"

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
        # Slurm runs a copy of this script; its #SBATCH line is the default lead.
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
        # A master rank plus one worker per task: one rank more than slots.
        export OMPI_MCA_rmaps_base_oversubscribe=${OMPI_MCA_rmaps_base_oversubscribe:-1}
        LAUNCH=(mpirun -n "$RANKS" "${EXTRA[@]}")
        ;;
    srun)
        LAUNCH=(srun --mpi="${VIBROBED_SRUN_MPI:-pmix}" -n "$RANKS" --overcommit "${EXTRA[@]}")
        ;;
    *) die "VIBROBED_LAUNCHER must be mpirun or srun, not '$LAUNCHER'" ;;
esac

# ----------------------------------------------------------------- status ---
archive_state() {   # prints complete / incomplete / absent / broken
    [[ -e $ARCHIVE ]] || { echo absent; return; }
    local json
    if ! json=$("$BIN" status "$ARCHIVE" --json 2>&1); then echo broken; return; fi
    case $json in
        *'"complete":true'*) echo complete ;;
        *'"complete":false'*) echo incomplete ;;
        *) echo broken ;;
    esac
}

log "campaign $CAMPAIGN, archive $ARCHIVE"
log "host $(hostname -s), $NTASKS task(s), $RANKS rank(s) via $LAUNCHER, time limit ${TIME_LIMIT:-?}, signal lead ${LEAD} s, grace ${GRACE} s, chain count $CHAIN_COUNT"
STATE=$(archive_state)
case $STATE in
    complete)
        log "archive is complete: nothing to run"
        "$BIN" status "$ARCHIVE"
        exit 0
        ;;
    broken)
        "$BIN" status "$ARCHIVE" --json >&2
        die "'$ARCHIVE' exists but vibrobed status cannot read it" 2
        ;;
    incomplete) CMD=(resume "$ARCHIVE") ;;
    absent) CMD=(sweep "$CAMPAIGN" --out "$ARCHIVE") ;;
esac
CMD+=(--grace "$GRACE")

if [[ -n $STOP_SIGNAL ]]; then
    RC=75
    log "signalled before the start: not launching"
else
    log "archive is $STATE: ${LAUNCH[*]} $BIN ${CMD[*]}"
    "${LAUNCH[@]}" "$BIN" "${CMD[@]}" &
    LAUNCHER_PID=$!
    # `wait` returns early when a trapped signal arrives: wait again until it has exited.
    while :; do
        wait "$LAUNCHER_PID"
        RC=$?
        kill -0 "$LAUNCHER_PID" 2>/dev/null || break
    done
    LAUNCHER_PID=""
    # Launchers sometimes report the signal instead of the ranks' code: trust the archive.
    if ((RC != 0 && RC != 2 && RC != 4 && RC != 75)); then
        case $(archive_state) in
            incomplete) log "launcher exited $RC; the archive is incomplete: treating it as interrupted (75)"; RC=75 ;;
        esac
    fi
fi

# ------------------------------------------------------------------ after ---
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
        [[ -r $script ]] || script=$SUBMIT_DIR/slurm/campaign.sbatch
    fi
    [[ -r $script ]] || { log "cannot find this script for the follow-up job (set VIBROBED_SBATCH_SCRIPT)"; return 1; }
    local args=(--parsable --dependency="afterany:$JOB_ID" --job-name="${SLURM_JOB_NAME:-vibrobed}"
        --ntasks="$NTASKS" --signal="B:USR1@$LEAD" --chdir="$PWD"
        --export="ALL,VIBROBED_CHAIN_COUNT=$((CHAIN_COUNT + 1)),VIBROBED_SIGNAL_LEAD=$LEAD")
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
    # Without this job's SLURM_* variables (SLURM_RESTART_COUNT would leak into the next job).
    local next clean=()
    while read -r v; do [[ $v == SLURM_CONF ]] || clean+=(-u "$v"); done < <(compgen -e | grep '^SLURM_')
    if next=$(env "${clean[@]}" sbatch "${args[@]}" "$script" "$CAMPAIGN" "$ARCHIVE"); then
        log "submitted follow-up job ${next%%;*} (afterany:$JOB_ID) to resume the archive"
        return 0
    fi
    log "sbatch of the follow-up job failed"
    return 1
}

case $RC in
    0) log "vibrobed exited 0: campaign complete" ;;
    4) log "vibrobed exited 4: campaign complete, some cases failed (rerun them with slurm/rerun.sbatch ARCHIVE --failed)" ;;
    2) log "vibrobed exited 2: bad input (campaign, archive or command line); nothing was changed" ;;
    75)
        log "vibrobed exited 75: interrupted${STOP_SIGNAL:+ by SIG$STOP_SIGNAL}, the archive is resumable"
        if [[ $STOP_SIGNAL == TERM ]]; then
            log "the job is being cancelled or killed: not continuing it (sbatch this script again to resume)"
            exit 75
        fi
        if requeue_or_chain; then exit 0; fi
        log "continue with: sbatch slurm/campaign.sbatch $CAMPAIGN $ARCHIVE"
        exit 75
        ;;
    *) log "vibrobed (via $LAUNCHER) exited $RC: unexpected error" ;;
esac
if ((RC == 0 || RC == 4)); then "$BIN" status "$ARCHIVE"; fi
exit "$RC"
