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
# VIBROBED_MAX_RESTARTS, VIBROBED_SETUP, VIBROBED_SBATCH_SCRIPT, VIBROBED_JOB_LIB; both
# scripts source slurm/vibrobed_job.sh.  See slurm/README.md.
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
# The job library lies next to the submitted script; Slurm runs a copy of this
# script from its spool directory, so ask Slurm where the original is.
for job_lib in "${VIBROBED_JOB_LIB:-}" \
    "$(dirname "$(scontrol show job "${SLURM_JOB_ID:-none}" 2>/dev/null | sed -n 's/^[[:space:]]*Command=\([^[:space:]]*\).*/\1/p' | head -n1)")/vibrobed_job.sh" \
    "${SLURM_SUBMIT_DIR:-$PWD}/slurm/vibrobed_job.sh" "$(dirname "$0")/vibrobed_job.sh"; do
    [[ -r $job_lib ]] && break
done
# shellcheck source=slurm/vibrobed_job.sh
source "$job_lib" || { echo "$SCRIPT_NAME: error: cannot find slurm/vibrobed_job.sh (set VIBROBED_JOB_LIB)" >&2; exit 2; }

job_environment
job_traps

# ------------------------------------------------------------------ input ---
usage="usage: sbatch slurm/rerun.sbatch ARCHIVE --failed | --case ID... | --where EXPR"
(($# >= 2)) || die "$usage"
ARCHIVE=$(abspath "$1")
shift
SELECTION=("$@")
case ${SELECTION[0]} in
    --failed | --case | --where) ;;
    *) die "$usage" ;;
esac
[[ -e $ARCHIVE ]] || die "archive '$ARCHIVE' does not exist"

job_binary
job_timing
job_launcher

# Set when this job has started the rerun: a restarted run then resumes instead.
MARKER=$ARCHIVE.rerun-job$JOB_ID

# -------------------------------------------------------------------- run ---
log "archive $ARCHIVE, selection: ${SELECTION[*]}"
job_describe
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
[[ -z $STOP_SIGNAL && ${CMD[0]} == rerun ]] && : >"$MARKER"
job_run "${CMD[@]}"

# ------------------------------------------------------------------ after ---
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
        if JOB_CONTINUE_WHAT="continue the rerun" job_continue "$SUBMIT_DIR/slurm/rerun.sbatch" \
            ",VIBROBED_RERUN_CONTINUE=1" "$ARCHIVE" "${SELECTION[@]}"; then
            # A requeued run finds the marker; a chained one has VIBROBED_RERUN_CONTINUE=1.
            [[ $JOB_CONTINUED == chain ]] && rm -f "$MARKER"
            exit 0
        fi
        rm -f "$MARKER"
        log "continue with: VIBROBED_RERUN_CONTINUE=1 sbatch slurm/rerun.sbatch $ARCHIVE ${SELECTION[*]}"
        exit 75
        ;;
    *) log "vibrobed (via $LAUNCHER) exited $RC: unexpected error" ;;
esac
rm -f "$MARKER"
if ((RC == 0 || RC == 4)); then "$BIN" status "$ARCHIVE"; fi
exit "$RC"
