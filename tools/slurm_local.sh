#!/usr/bin/env bash
# tools/slurm_local.sh — a private single-node Slurm (munged + slurmctld + slurmd)
# for the project's tests.  See docs/SLURM_LOCAL.md.
#
#   tools/slurm_local.sh start DIR   install packages if missing, start the daemons,
#                                    wait until the node is idle
#   tools/slurm_local.sh stop DIR    cancel jobs, stop the daemons started for DIR,
#                                    remove the short munge socket directory
#   tools/slurm_local.sh env DIR     print `export ...` lines (eval them)
#   tools/slurm_local.sh status DIR  exit 0 if the instance in DIR is up
#
# Everything lives under DIR except the munge socket, which goes into a short
# /tmp/vbm-XXXXXX directory (UNIX socket paths are limited to ~108 bytes).
# Must run as root (the daemons run as root, SlurmUser=root).
#
# Environment knobs:
#   VBM_SLURM_TIMEOUT   seconds to wait for the node to become idle (default 60)
set -euo pipefail

PROG=tools/slurm_local.sh
PACKAGES=(slurmctld slurmd slurm-client munge)
TIMEOUT=${VBM_SLURM_TIMEOUT:-60}

die() { echo "$PROG: error: $*" >&2; exit 1; }
log() { echo "$PROG: $*" >&2; }

usage() {
    echo "usage: $PROG {start|stop|env|status} DIR" >&2
    exit 2
}

# ---------------------------------------------------------------- helpers ---

# shellcheck source=tools/slurm_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm_common.sh"

# Kill a pid (TERM, then KILL after a grace period).  Only if it is still
# the process we started: its environment must carry our instance marker.
kill_pid() {
    local pid=$1 what=$2 i
    pid_alive "$pid" || return 0
    if ! is_ours "$pid"; then
        log "pid $pid ($what) is not part of this instance; not killing it"
        return 0
    fi
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do
        pid_alive "$pid" || return 0
        sleep 0.2
    done
    log "$what (pid $pid) ignored SIGTERM; sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    for ((i = 0; i < 25; i++)); do
        pid_alive "$pid" || return 0
        sleep 0.2
    done
    log "warning: $what (pid $pid) is still alive"
}

# The daemons are started with VBM_SLURM_INSTANCE=$DIR in their environment;
# slurmstepd inherits it.  Job processes of this instance are recognised by
# SLURM_CONF=$CONF together with a SLURM_JOB_ID.
proc_env() { { tr '\0' '\n' <"/proc/$1/environ"; } 2>/dev/null || true; }

is_ours() {   # is_ours PID [jobs]: a daemon/slurmstepd (or, with "jobs", a job process) of ours
    local envs
    envs=$(proc_env "$1")
    [[ -n $envs ]] || return 1
    grep -qxF "VBM_SLURM_INSTANCE=$DIR" <<<"$envs" && return 0
    [[ ${2:-} == jobs ]] || return 1
    grep -qxF "SLURM_CONF=$CONF" <<<"$envs" && grep -q '^SLURM_JOB_ID=' <<<"$envs"
}

# Pids of this shell and its ancestors: never killed.
ancestors() {
    local p=$BASHPID
    while [[ -n $p && $p != 0 && $p != 1 ]]; do
        printf '%s\n' "$p"
        p=$(awk '/^PPid:/ {print $2}' "/proc/$p/status" 2>/dev/null || true)
    done
}

# All live processes of this instance (daemons, slurmstepd, job processes),
# except the caller's own chain.
our_pids() {
    local d pid skip
    skip=" $(ancestors | tr '\n' ' ') "
    for d in /proc/[0-9]*; do
        pid=${d#/proc/}
        [[ $skip == *" $pid "* ]] && continue
        if is_ours "$pid" jobs; then printf '%s\n' "$pid"; fi
    done
}

# -------------------------------------------------------------- layout ---

setup_paths() {
    DIR=$(abspath "$1")
    CONF=$DIR/slurm.conf
    LOGDIR=$DIR/log
    RUNDIR_FILE=$DIR/munge-rundir     # holds the path of the short socket dir
    MUNGE_PID=$DIR/run/munged.pid
    CTLD_PID=$DIR/run/slurmctld.pid
    SLURMD_PID=$DIR/run/slurmd.pid
    RUNDIR=""
    if [[ -s $RUNDIR_FILE ]]; then RUNDIR=$(<"$RUNDIR_FILE"); fi
}

print_logs() {
    local f
    for f in "$LOGDIR"/munged.log "$LOGDIR"/slurmctld.log "$LOGDIR"/slurmd.log \
        "$LOGDIR"/slurmctld.stderr "$LOGDIR"/slurmd.stderr "$LOGDIR"/munged.stderr; do
        [[ -s $f ]] || continue
        echo "----- $f (last 40 lines) -----" >&2
        tail -n 40 "$f" >&2
    done
}

fail_start() {
    echo "$PROG: error: $*" >&2
    print_logs
    echo "$PROG: (the half-started instance is left for inspection; run: $PROG stop $DIR)" >&2
    exit 1
}

instance_up() {
    [[ -f $CONF ]] || return 1
    pid_alive "$(read_pid "$MUNGE_PID")" || return 1
    pid_alive "$(read_pid "$CTLD_PID")" || return 1
    pid_alive "$(read_pid "$SLURMD_PID")" || return 1
    local st
    st=$(SLURM_CONF=$CONF timeout 10 sinfo -h -N -o '%T' 2>/dev/null | head -n1) || return 1
    [[ $st == idle* || $st == mixed* || $st == allocated* || $st == completing* ]]
}

# --------------------------------------------------------------- start ---

cmd_start() {
    [[ $(id -u) -eq 0 ]] || die "must run as root (the daemons run with SlurmUser=root)"
    ensure_packages

    if instance_up; then
        log "instance in $DIR is already running"
        return 0
    fi
    # Leftovers from an earlier, failed or killed start: clean them first.
    if [[ -e $DIR/run || -e $RUNDIR_FILE ]]; then
        log "cleaning up a previous instance in $DIR"
        cmd_stop quiet
        setup_paths "$DIR"
    fi

    mkdir -p "$DIR" "$LOGDIR" "$DIR/run" "$DIR/state"
    chmod 0755 "$DIR" "$DIR/run"

    # --- munge: short, world-executable socket directory -------------------
    RUNDIR=$(mktemp -d /tmp/vbm-XXXXXX)
    chmod 0755 "$RUNDIR"
    printf '%s\n' "$RUNDIR" >"$RUNDIR_FILE"
    # slurmd's spool holds the slurmstepd sockets (NODE_JOBID.STEPID), so it
    # needs a short path too.
    install -d -m 0755 "$RUNDIR/spool"
    local sock=$RUNDIR/munge.sock node
    node=$(hostname -s)
    [[ -n $node ]] || die "empty short hostname"
    ((${#sock} < 100)) || die "munge socket path too long: $sock"
    local stepsock="$RUNDIR/spool/${node}_4294967295.4294967295"
    ((${#stepsock} < 108)) || die "slurmstepd socket path would be too long: $stepsock"

    # Key, seed and log in private (0700) places; munged refuses keys and
    # logs in group/world-writable directories.
    install -d -m 0700 "$DIR/munge"
    local key=$DIR/munge/munge.key
    if [[ ! -s $key ]]; then
        if command -v mungekey >/dev/null 2>&1 || [[ -x /usr/sbin/mungekey ]]; then
            PATH=$PATH:/usr/sbin mungekey --create --keyfile="$key" --force >/dev/null 2>&1 || true
        fi
        [[ -s $key ]] || dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
    fi
    chmod 0600 "$key"

    export VBM_SLURM_INSTANCE=$DIR
    export SLURM_CONF=$CONF
    local munged=/usr/sbin/munged
    [[ -x $munged ]] || munged=$(command -v munged) || die "munged not found"
    "$munged" --force \
        --socket="$sock" \
        --key-file="$key" \
        --log-file="$LOGDIR/munged.log" \
        --pid-file="$MUNGE_PID" \
        --seed-file="$DIR/munge/munged.seed" \
        </dev/null >"$LOGDIR/munged.stderr" 2>&1 ||
        fail_start "munged failed to start"
    local i
    for ((i = 0; i < 50; i++)); do
        [[ -S $sock ]] && break
        sleep 0.1
    done
    [[ -S $sock ]] || fail_start "munged did not create its socket $sock"
    munge -n -S "$sock" | unmunge -S "$sock" >/dev/null 2>&1 ||
        fail_start "munge/unmunge round trip through $sock failed"

    # --- slurm.conf --------------------------------------------------------
    local ports ctld_port slurmd_port
    ports=$(free_ports 2) || fail_start "could not pick free ports"
    ctld_port=$(sed -n 1p <<<"$ports")
    slurmd_port=$(sed -n 2p <<<"$ports")

    {
        slurm_conf title="a private single-node test instance." cluster=vbm "host=$node(127.0.0.1)" \
            ctld_port="$ctld_port" slurmd_port="$slurmd_port" socket="$sock" spool="$RUNDIR/spool" \
            slurmd_pid="$SLURMD_PID" slurmd_log="$LOGDIR/slurmd.log"
        echo "NodeName=$node NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN"
        echo "PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP"
    } >"$CONF"
    : >"$DIR/plugstack.conf"

    # --- slurmctld, slurmd (they daemonize and write their pid files) ------
    local sbin=/usr/sbin
    "$sbin/slurmctld" -f "$CONF" </dev/null >"$LOGDIR/slurmctld.stderr" 2>&1 ||
        fail_start "slurmctld failed to start"
    "$sbin/slurmd" -f "$CONF" -N "$node" </dev/null >"$LOGDIR/slurmd.stderr" 2>&1 ||
        fail_start "slurmd failed to start"

    # --- wait for the node ---------------------------------------------------
    local deadline=$((SECONDS + TIMEOUT)) st=""
    while ((SECONDS < deadline)); do
        st=$(timeout 10 sinfo -h -N -n "$node" -o '%T' 2>/dev/null | head -n1 || true)
        [[ $st == idle ]] && break
        if ! pid_alive "$(read_pid "$CTLD_PID")" && ((SECONDS > 3)); then
            [[ -s $CTLD_PID ]] || sleep 1
            pid_alive "$(read_pid "$CTLD_PID")" || fail_start "slurmctld died"
        fi
        sleep 0.5
    done
    [[ $st == idle ]] ||
        fail_start "node $node not idle after ${TIMEOUT}s (state: '${st:-no answer}')"
    pid_alive "$(read_pid "$SLURMD_PID")" || fail_start "slurmd is not running"
    log "up: node $node idle, slurmctld port $ctld_port, slurmd port $slurmd_port, munge socket $sock"
    log "use: eval \"\$($PROG env $DIR)\""
}

# ---------------------------------------------------------------- stop ---

cmd_stop() {
    local quiet=${1:-}
    local have_conf=0
    [[ -f $CONF ]] && have_conf=1

    # Cancel jobs first so that slurmd/slurmstepd clean them up.
    if ((have_conf)) && pid_alive "$(read_pid "$CTLD_PID")"; then
        SLURM_CONF=$CONF timeout 10 scancel --full --quiet --partition=debug >/dev/null 2>&1 || true
        local i n
        for ((i = 0; i < 20; i++)); do
            n=$(SLURM_CONF=$CONF timeout 5 squeue -h -o "%i" 2>/dev/null | wc -l) || n=0
            ((n == 0)) && break
            sleep 0.5
        done
    fi

    # slurmd and slurmctld take ~2 s each to shut down: stop them together.
    kill_pid "$(read_pid "$SLURMD_PID")" slurmd &
    kill_pid "$(read_pid "$CTLD_PID")" slurmctld &
    wait

    # Anything else carrying our marker: slurmstepd, job processes.
    local pid left
    for pid in $(our_pids); do
        [[ $pid == "$(read_pid "$MUNGE_PID")" ]] && continue
        kill -KILL "$pid" 2>/dev/null || true
    done

    kill_pid "$(read_pid "$MUNGE_PID")" munged

    left=$(our_pids | tr '\n' ' ')
    [[ -z ${left// /} ]] || log "warning: processes of this instance still alive: $left"

    rm -f "$MUNGE_PID" "$CTLD_PID" "$SLURMD_PID"
    if [[ -n $RUNDIR && $RUNDIR == /tmp/vbm-* && -d $RUNDIR ]]; then
        rm -rf -- "$RUNDIR"
    fi
    rm -f "$RUNDIR_FILE"
    [[ -n $quiet ]] || log "stopped instance in $DIR"
}

# ----------------------------------------------------------------- env ---

cmd_env() {
    [[ -f $CONF ]] || die "no slurm.conf in $DIR (start it first)"
    printf 'export SLURM_CONF=%q\n' "$CONF"
    printf 'export VBM_SLURM_DIR=%q\n' "$DIR"
}

# ---------------------------------------------------------------- main ---

(($# == 2)) || usage
cmd=$1
[[ -n $2 ]] || usage
setup_paths "$2"
case $cmd in
    start) cmd_start ;;
    stop) cmd_stop ;;
    env) cmd_env ;;
    status) if instance_up; then echo up; else echo down; exit 1; fi ;;
    *) usage ;;
esac
