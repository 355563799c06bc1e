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
#   VIBROBED_SETUP         a file sourced at the start (module loads, the cluster's MPI settings),
#                          after the workstation-only settings of tools/env.sh that sbatch copied
#                          from the submitting shell have been cleared (slurm/vibrobed_job.sh)
#   VIBROBED_JOB_LIB       path of slurm/vibrobed_job.sh (default: next to the submitted script)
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
(($# >= 1 && $# <= 2)) || die "usage: sbatch slurm/campaign.sbatch CAMPAIGN [ARCHIVE]"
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

job_binary
job_timing
job_launcher

# -------------------------------------------------------------------- run ---
log "campaign $CAMPAIGN, archive $ARCHIVE"
job_describe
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
JOB_RUN_PREFIX="archive is $STATE: " job_run "${CMD[@]}"

# ------------------------------------------------------------------ after ---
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
        if job_continue "$SUBMIT_DIR/slurm/campaign.sbatch" "" "$CAMPAIGN" "$ARCHIVE"; then exit 0; fi
        log "continue with: sbatch slurm/campaign.sbatch $CAMPAIGN $ARCHIVE"
        exit 75
        ;;
    *) log "vibrobed (via $LAUNCHER) exited $RC: unexpected error" ;;
esac
if ((RC == 0 || RC == 4)); then "$BIN" status "$ARCHIVE"; fi
exit "$RC"
