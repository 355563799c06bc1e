# slurm/vibrobed_job.sh — what slurm/campaign.sbatch and slurm/rerun.sbatch share.
# Sourced by them (never run): the job's environment, the signal traps, the grace,
# the launcher, the archive's state, the launch itself and the requeue/chain.
#
# The calling script sets SCRIPT_NAME before sourcing and then calls, in order:
#   job_environment            clear workstation-only settings, source VIBROBED_SETUP
#   job_traps                  USR1/TERM -> forward SIGUSR1 to the launcher
#   job_binary                 BIN (VIBROBED_BIN or SUBMIT_DIR/build/src/app/vibrobed)
#   job_timing                 LEAD, GRACE, TIME_LIMIT, LIMIT_S
#   job_launcher               NTASKS, RANKS, LAUNCHER, LAUNCH (the command prefix)
#   job_run CMD...             runs LAUNCH BIN CMD --grace GRACE; sets RC
#   job_continue SCRIPT EXPORTS ARGS...   on 75: requeue, or chain a follow-up job
# and archive_state (complete / incomplete / absent / broken) whenever it needs it.

JOB_ID=${SLURM_JOB_ID:-none}
RESTART=${SLURM_RESTART_COUNT:-0}
CHAIN_COUNT=${VIBROBED_CHAIN_COUNT:-0}
SUBMIT_DIR=${SLURM_SUBMIT_DIR:-$PWD}
STOP_SIGNAL=""
LAUNCHER_PID=""

log() { printf '%s %s[job %s, restart %s]: %s\n' "$(date '+%F %T')" "$SCRIPT_NAME" "$JOB_ID" "$RESTART" "$*"; }
die() { log "error: $*"; exit "${2:-2}"; }
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s/%s\n' "$PWD" "$1" ;; esac; }

# ------------------------------------------------------------ environment ---

# loopback_only LIST: every entry of an Open MPI interface list is the loopback device.
loopback_only() {
    local entry entries
    IFS=, read -r -a entries <<<"$1"
    ((${#entries[@]} > 0)) || return 1
    for entry in "${entries[@]}"; do
        case $entry in lo | lo0 | 127.* | ::1 | ::1/*) ;; *) return 1 ;; esac
    done
}

# sbatch copies the submitting shell's environment into the job. tools/env.sh
# (a workstation: root, 2 cores, loopback only) sets things that break or
# endanger a cluster job: running as root, oversubscription, MPI traffic kept
# on `lo` (ranks on different nodes could never connect), and its fabric
# choice (no InfiniBand). They are cleared here, before the site's setup
# (VIBROBED_SETUP) sets what the cluster really needs.
job_clear_workstation_env() {
    local cleared=() v pair name value
    for v in OMPI_ALLOW_RUN_AS_ROOT OMPI_ALLOW_RUN_AS_ROOT_CONFIRM OMPI_MCA_rmaps_base_oversubscribe; do
        if [[ -n ${!v+set} ]]; then cleared+=("$v"); unset "$v"; fi
    done
    for v in OMPI_MCA_btl_tcp_if_include OMPI_MCA_oob_tcp_if_include; do
        if [[ -n ${!v+set} ]] && loopback_only "${!v}"; then cleared+=("$v=${!v}"); unset "$v"; fi
    done
    # The rest of what tools/env.sh set, if it still has the value env.sh gave it.
    for pair in ${VIBROBED_WORKSTATION_ENV:-}; do
        name=${pair%%=*}
        value=${pair#*=}
        [[ $name =~ ^[A-Za-z_][A-Za-z0-9_]*$ ]] || continue
        if [[ -n ${!name+set} && ${!name} == "$value" ]]; then cleared+=("$name=$value"); unset "$name"; fi
    done
    unset VIBROBED_WORKSTATION_ENV
    if ((${#cleared[@]} > 0)); then
        log "cleared workstation-only settings copied from the submitting environment: ${cleared[*]}"
    fi
}

job_environment() {
    job_clear_workstation_env
    if [[ -n ${VIBROBED_SETUP:-} ]]; then
        # shellcheck disable=SC1090
        source "$VIBROBED_SETUP" || die "could not source VIBROBED_SETUP=$VIBROBED_SETUP"
    fi
    # Typical cluster setup (or put it into the VIBROBED_SETUP file):
    # module load gcc/12 openmpi/4.1 hdf5/1.10-parallel
}

# ---------------------------------------------------------------- signals ---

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

job_traps() {
    trap 'on_signal USR1' USR1
    trap 'on_signal TERM' TERM
}

# ----------------------------------------------------------------- binary ---

job_binary() {
    BIN=${VIBROBED_BIN:-$SUBMIT_DIR/build/src/app/vibrobed}
    [[ -x $BIN ]] || die "vibrobed binary '$BIN' not found or not executable (set VIBROBED_BIN, or build with slurm/build_cluster.sh)"
}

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
        # Slurm runs a copy of the job script; its #SBATCH line is the default lead.
        spec=$(sed -n 's/^#SBATCH[[:space:]]\{1,\}--signal=\([^[:space:]]*\).*/\1/p' "$0" 2>/dev/null | head -n1)
    fi
    if [[ $spec =~ @([0-9]+) ]]; then echo "${BASH_REMATCH[1]}"; else echo 120; fi
}

job_timing() {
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
}

job_launcher() {
    NTASKS=${SLURM_NTASKS:-1}
    RANKS=${VIBROBED_RANKS:-$((NTASKS + 1))}
    LAUNCHER=${VIBROBED_LAUNCHER:-mpirun}
    local extra=()
    read -r -a extra <<<"${VIBROBED_LAUNCHER_ARGS:-}"
    case $LAUNCHER in
        mpirun)
            # The master rank mostly sleeps: one rank more than slots is by design. (A variable,
            # not --oversubscribe: other MPIs ignore it. The submitter's value was cleared.)
            if ((RANKS > NTASKS)); then export OMPI_MCA_rmaps_base_oversubscribe=${OMPI_MCA_rmaps_base_oversubscribe:-1}; fi
            LAUNCH=(mpirun -n "$RANKS" "${extra[@]}")
            ;;
        srun)
            LAUNCH=(srun --mpi="${VIBROBED_SRUN_MPI:-pmix}" -n "$RANKS" --overcommit "${extra[@]}")
            ;;
        *) die "VIBROBED_LAUNCHER must be mpirun or srun, not '$LAUNCHER'" ;;
    esac
}

job_describe() {   # the one-line summary every job log starts with
    log "host $(hostname -s), $NTASKS task(s), $RANKS rank(s) via $LAUNCHER, time limit ${TIME_LIMIT:-?}, signal lead ${LEAD} s, grace ${GRACE} s, chain count $CHAIN_COUNT"
}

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

# ------------------------------------------------------------------- run ---

# job_run CMD...: launch vibrobed CMD --grace GRACE and wait for it; sets RC.
job_run() {
    local cmd=("$@" --grace "$GRACE")
    if [[ -n $STOP_SIGNAL ]]; then
        RC=75
        log "signalled before the start: not launching"
        return
    fi
    log "${JOB_RUN_PREFIX:-}${LAUNCH[*]} $BIN ${cmd[*]}"
    "${LAUNCH[@]}" "$BIN" "${cmd[@]}" &
    LAUNCHER_PID=$!
    # `wait` returns early when a trapped signal arrives: wait again until it has exited.
    while :; do
        wait "$LAUNCHER_PID"
        RC=$?
        kill -0 "$LAUNCHER_PID" 2>/dev/null || break
    done
    LAUNCHER_PID=""
    # Launchers report a signal or a lost node instead of the ranks' code: trust the archive.
    if ((RC != 0 && RC != 2 && RC != 4 && RC != 75)) && [[ $(archive_state) == incomplete ]]; then
        log "launcher exited $RC; the archive is incomplete: treating it as interrupted (75)"
        RC=75
    fi
}

# ------------------------------------------------------------ continuation ---

# job_continue SCRIPT EXPORTS ARG...: after exit 75, requeue this job, or (VIBROBED_CHAIN=1,
# or when requeueing is refused) submit SCRIPT ARG... as a follow-up job depending on this
# one, with EXPORTS (",NAME=VALUE...") added to its environment. Sets JOB_CONTINUED to
# requeue or chain; returns 1 if neither worked.
job_continue() {
    local default_script=$1 exports=$2
    shift 2
    JOB_CONTINUED=""
    if ((RESTART + CHAIN_COUNT >= ${VIBROBED_MAX_RESTARTS:-20})); then
        log "not continuing: ${RESTART} restart(s) + ${CHAIN_COUNT} chained job(s) reached VIBROBED_MAX_RESTARTS=${VIBROBED_MAX_RESTARTS:-20}"
        return 1
    fi
    if [[ ${VIBROBED_CHAIN:-0} != 1 ]]; then
        log "requeueing job $JOB_ID (scontrol requeue); the next run resumes the archive"
        if scontrol requeue "$JOB_ID"; then JOB_CONTINUED=requeue; return 0; fi
        log "scontrol requeue failed (job submitted without --requeue, or JobRequeue=0?): submitting a follow-up job instead"
    fi
    local script=${VIBROBED_SBATCH_SCRIPT:-}
    if [[ -z $script ]]; then
        script=$(scontrol show job "$JOB_ID" 2>/dev/null | sed -n 's/^[[:space:]]*Command=\([^[:space:]]*\).*/\1/p' | head -n1)
        [[ -r $script ]] || script=$default_script
    fi
    [[ -r $script ]] || { log "cannot find the job script for the follow-up job (set VIBROBED_SBATCH_SCRIPT)"; return 1; }
    local args=(--parsable --dependency="afterany:$JOB_ID" --job-name="${SLURM_JOB_NAME:-vibrobed}"
        --ntasks="$NTASKS" --signal="B:USR1@$LEAD" --chdir="$PWD"
        --export="ALL,VIBROBED_CHAIN_COUNT=$((CHAIN_COUNT + 1)),VIBROBED_SIGNAL_LEAD=$LEAD$exports")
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
    local next clean=() v
    while read -r v; do [[ $v == SLURM_CONF ]] || clean+=(-u "$v"); done < <(compgen -e | grep '^SLURM_')
    if next=$(env "${clean[@]}" sbatch "${args[@]}" "$script" "$@"); then
        log "submitted follow-up job ${next%%;*} (afterany:$JOB_ID) to ${JOB_CONTINUE_WHAT:-resume the archive}"
        JOB_CONTINUED=chain
        return 0
    fi
    log "sbatch of the follow-up job failed"
    return 1
}
