#!/usr/bin/env bash
# tools/slurm_cluster.sh — a private three-node Slurm cluster on this machine for the
# tests: every compute node in its own network namespace, with its own address,
# hostname, munged and slurmd; one slurmctld. See docs/SLURM_LOCAL.md.
#
#   tools/slurm_cluster.sh start DIR            install packages if missing, build the
#                                               network, start the daemons, wait until
#                                               every node is idle
#   tools/slurm_cluster.sh stop DIR             cancel jobs, kill everything on the nodes,
#                                               delete the namespaces and the socket dir
#   tools/slurm_cluster.sh env DIR              print `export ...` lines (eval them)
#   tools/slurm_cluster.sh status DIR           exit 0 if every node answers
#   tools/slurm_cluster.sh kill-node DIR NODE   kill -9 every process in NODE's namespace
#   tools/slurm_cluster.sh boot-node DIR NODE   start NODE's munged and slurmd again
#   tools/slurm_cluster.sh exec DIR NODE CMD... run CMD on NODE (its network, hostname, mounts)
#
# Network: namespaces vbc<ID>-sw (a bridge, the "switch") and vbc<ID>-vbn1..3 (eth0,
# NET.1..3/24), and a veth vbc<ID>h in the calling namespace with NET.254/24, where NET
# is 10.213.X with X picked unused. slurmctld and its munged run in the calling
# namespace on NET.254. Nothing else on the machine is changed; traffic goes only to
# these addresses. Each node's processes see a private /etc/hosts (the cluster's
# names) and their own munge socket directory, both bind-mounted in the node's mount
# namespace. Everything lives under DIR except RUNDIR=/tmp/vbmc-<ID> (short UNIX
# socket paths). Must run as root.
#
# Environment knobs:
#   VBM_SLURM_TIMEOUT   seconds to wait for the nodes to become idle (default 90)
set -euo pipefail

PROG=tools/slurm_cluster.sh
PACKAGES=(slurmctld slurmd slurm-client munge iproute2)
TIMEOUT=${VBM_SLURM_TIMEOUT:-90}
NODES=(vbn1 vbn2 vbn3)

die() { echo "$PROG: error: $*" >&2; exit 1; }
log() { echo "$PROG: $*" >&2; }
usage() {
    echo "usage: $PROG {start|stop|env|status} DIR | {kill-node|boot-node} DIR NODE | exec DIR NODE CMD..." >&2
    exit 2
}

# shellcheck source=tools/slurm_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm_common.sh"

# ------------------------------------------------------------------ layout ---

setup_paths() {
    DIR=$(abspath "$1")
    CONF=$DIR/slurm.conf
    STATE=$DIR/cluster.env   # ID, NET, RUNDIR: written once the network is being built
    LOGDIR=$DIR/log
    CTLD_PID=$DIR/run/slurmctld.pid
    ID="" NET="" RUNDIR=""
    if [[ -s $STATE ]]; then
        # shellcheck disable=SC1090
        source "$STATE"
    fi
}

ns_of() { printf 'vbc%s-%s\n' "$ID" "$1"; }
known_node() { local n; for n in "${NODES[@]}"; do [[ $n == "$1" ]] && return 0; done; return 1; }
ns_exists() { [[ -n $ID && -e /run/netns/$(ns_of "$1") ]]; }
ns_pids() { ns_exists "$1" && ip netns pids "$(ns_of "$1")" 2>/dev/null || true; }

print_logs() {
    local f
    for f in "$LOGDIR"/*.log "$LOGDIR"/*.stderr; do
        [[ -s $f ]] || continue
        echo "----- $f (last 25 lines) -----" >&2
        tail -n 25 "$f" >&2
    done
}

fail_start() {
    echo "$PROG: error: $*" >&2
    print_logs
    echo "$PROG: (the half-started cluster is left for inspection; run: $PROG stop $DIR)" >&2
    exit 1
}

node_states() {   # "vbn1=idle vbn2=idle ..." as slurmctld sees them
    SLURM_CONF=$CONF timeout 10 sinfo -h -N -o '%N=%T' 2>/dev/null | sort -u | tr '\n' ' ' || true
}

all_idle() {
    local st n
    st=" $(node_states)"
    for n in "${NODES[@]}"; do [[ $st == *" $n=idle "* ]] || return 1; done
}

# ----------------------------------------------------------------- network ---

pick_net() {   # an unused 10.213.X (no address or route of this namespace in it)
    local x used i
    used=$({ ip -o -4 addr show; ip -4 route show table all; } 2>/dev/null || true)
    for ((i = 0; i < 200; i++)); do
        x=$((RANDOM % 250 + 2))
        grep -q "10\.213\.$x\." <<<"$used" || { printf '10.213.%s\n' "$x"; return 0; }
    done
    return 1
}

build_network() {
    local sw n i=0 hostif
    sw=$(ns_of sw)
    hostif=vbc${ID}h
    ip netns add "$sw"
    ip -n "$sw" link set lo up
    ip -n "$sw" link add br0 type bridge
    ip -n "$sw" link set br0 up
    for n in "${NODES[@]}"; do
        i=$((i + 1))
        ip netns add "$(ns_of "$n")"
        ip -n "$(ns_of "$n")" link set lo up
        ip -n "$(ns_of "$n")" link add eth0 type veth peer name "p$i" netns "$sw"
        ip -n "$sw" link set "p$i" master br0
        ip -n "$sw" link set "p$i" up
        ip -n "$(ns_of "$n")" addr add "$NET.$i/24" dev eth0
        ip -n "$(ns_of "$n")" link set eth0 up
    done
    ip link add "$hostif" type veth peer name head netns "$sw"
    ip -n "$sw" link set head master br0
    ip -n "$sw" link set head up
    ip addr add "$NET.254/24" dev "$hostif"
    ip link set "$hostif" up
}

# ------------------------------------------------------------------- munge ---

start_munged() {   # start_munged NAME: a munged on the socket RUNDIR/munge/munge.sock
    local name=$1 sock=$RUNDIR/munge/munge.sock i
    /usr/sbin/munged --force --socket="$sock" --key-file="$DIR/munge/munge.key" \
        --log-file="$LOGDIR/munged-$name.log" --pid-file="$DIR/run/munged-$name.pid" \
        --seed-file="$DIR/munge/seed-$name" </dev/null >"$LOGDIR/munged-$name.stderr" 2>&1 || return 1
    for ((i = 0; i < 50; i++)); do
        [[ -S $sock ]] && break
        sleep 0.1
    done
    munge -n -S "$sock" | unmunge -S "$sock" >/dev/null 2>&1
}

# ------------------------------------------------------------------- nodes ---

# boot NODE: in the node's network namespace (and a new mount and UTS namespace), set
# its hostname, bind its own munge directory and the cluster's hosts file, start its
# munged and slurmd. Both daemonize; every process they start stays in the namespaces.
# (nsenter, not `ip netns exec`: that remounts /sys, hiding /sys/fs/cgroup from slurmd.)
boot() {
    local node=$1
    known_node "$node" || die "unknown node '$node' (${NODES[*]})"
    ns_exists "$node" || die "node $node has no namespace (start the cluster first)"
    [[ -z $(ns_pids "$node") ]] || die "node $node is running (kill-node it first)"
    rm -f "$DIR/run/slurmd-$node.pid" "$DIR/run/munged-$node.pid" "$RUNDIR/$node/munge/"*
    export -f start_munged
    # shellcheck disable=SC2097,SC2098  # the inner shell gets them from its environment
    VBM_SLURM_INSTANCE=$DIR SLURM_CONF=$CONF DIR=$DIR RUNDIR=$RUNDIR LOGDIR=$LOGDIR \
        nsenter --net="/run/netns/$(ns_of "$node")" unshare --mount --propagation private --uts -- bash -c '
            set -e
            node=$1
            hostname "$node"
            mount --bind "$RUNDIR/$node/munge" "$RUNDIR/munge"
            mount --bind "$DIR/hosts" /etc/hosts
            start_munged "$node" || { echo "munged of $node failed" >&2; exit 1; }
            /usr/sbin/slurmd -f "$SLURM_CONF" -N "$node" </dev/null >"$LOGDIR/slurmd-$node.stderr" 2>&1
        ' boot "$node" || return 1
}

kill_node() {   # kill -9 every process in the node's network namespace, until none is left
    local node=$1 pids i
    known_node "$node" || die "unknown node '$node' (${NODES[*]})"
    for ((i = 0; i < 50; i++)); do
        pids=$(ns_pids "$node")
        [[ -z $pids ]] && return 0
        # shellcheck disable=SC2086
        kill -KILL $pids 2>/dev/null || true
        sleep 0.2
    done
    log "warning: processes left on $node: $(ns_pids "$node" | tr '\n' ' ')"
    return 1
}

# ------------------------------------------------------------------- start ---

marked_pids() {   # the processes started with VBM_SLURM_INSTANCE=DIR, but not this shell's own
    local d pid
    for d in /proc/[0-9]*; do
        pid=${d#/proc/}
        [[ $pid == "$$" || $pid == "$BASHPID" ]] && continue
        if { tr '\0' '\n' <"$d/environ"; } 2>/dev/null | grep -qxF "VBM_SLURM_INSTANCE=$DIR"; then echo "$pid"; fi
    done
}

reap_stale() {   # remove the clusters whose owner (the shell that started them) is gone
    local f owner
    for f in /tmp/vbmc-*/instance; do
        [[ -f $f ]] || continue
        owner=$(sed -n 's/^OWNER=//p' "$f")
        pid_alive "$owner" && continue
        (
            # shellcheck disable=SC1090
            source "$f"
            CONF=$DIR/slurm.conf STATE=$DIR/cluster.env LOGDIR=$DIR/log CTLD_PID=$DIR/run/slurmctld.pid
            log "removing a stale cluster (ID $ID, in $DIR, started by pid $OWNER, which is gone)"
            cmd_stop quiet
        )
    done
}

write_conf() {
    local ctld_port=$1 host i=0 n
    host=$(hostname -s)
    {
        slurm_conf title="a private three-node test cluster (nodes in network namespaces)." \
            cluster="vbc$ID" "host=$host($NET.254)" ctld_port="$ctld_port" slurmd_port=6818 \
            socket="$RUNDIR/munge/munge.sock" spool="$RUNDIR/spool/%n" slurmd_pid="$DIR/run/slurmd-%n.pid" \
            slurmd_log="$LOGDIR/slurmd-%n.log" slurmd_timeout=20 extra="MessageTimeout=10"
        for n in "${NODES[@]}"; do
            i=$((i + 1))
            echo "NodeName=$n NodeAddr=$NET.$i NodeHostname=$n CPUs=1 State=UNKNOWN"
        done
        echo "PartitionName=debug Nodes=$(IFS=,; echo "${NODES[*]}") Default=YES MaxTime=INFINITE State=UP"
    } >"$CONF"
    : >"$DIR/plugstack.conf"
    {
        echo "127.0.0.1 localhost"
        echo "$NET.254 $host"
        i=0
        for n in "${NODES[@]}"; do i=$((i + 1)); echo "$NET.$i $n"; done
    } >"$DIR/hosts"
}

cmd_start() {
    [[ $(id -u) -eq 0 ]] || die "must run as root (network namespaces; the daemons run as root)"
    ensure_packages
    if [[ -s $STATE ]]; then
        if cmd_status >/dev/null 2>&1; then log "cluster in $DIR is already running"; return 0; fi
        log "cleaning up a previous cluster in $DIR"
        cmd_stop quiet
        setup_paths "$DIR"
    fi
    reap_stale
    local i
    for ((i = 0; i < 20; i++)); do
        ID=$(od -An -N2 -tx2 /dev/urandom | tr -d ' \n')
        [[ -e /run/netns/$(ns_of sw) || -e /tmp/vbmc-$ID ]] || break
    done
    NET=$(pick_net) || die "no unused 10.213.X/24 network"
    RUNDIR=/tmp/vbmc-$ID
    # A fresh cluster: no job state or logs of an earlier one.
    rm -rf "${DIR:?}/state" "$LOGDIR"
    mkdir -p "$DIR" "$LOGDIR" "$DIR/run" "$DIR/state"
    chmod 0755 "$DIR" "$DIR/run"
    install -d -m 0755 "$RUNDIR" "$RUNDIR/munge" "$RUNDIR/spool"
    printf 'ID=%s\nNET=%s\nRUNDIR=%s\n' "$ID" "$NET" "$RUNDIR" >"$STATE"
    # Who owns it: a later start removes the cluster once this shell is gone (a test
    # killed by its timeout cannot run its exit trap).
    printf 'DIR=%q\nID=%q\nNET=%q\nRUNDIR=%q\nOWNER=%q\n' "$DIR" "$ID" "$NET" "$RUNDIR" "${VBM_CLUSTER_OWNER:-$PPID}" \
        >"$RUNDIR/instance"

    build_network || fail_start "could not build the network (ip netns, veth, bridge)"
    # One munge key for the whole cluster, as on a real one; a munged per node.
    install -d -m 0700 "$DIR/munge"
    dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
    chmod 0600 "$DIR/munge/munge.key"
    local n ports
    for n in "${NODES[@]}"; do install -d -m 0755 "$RUNDIR/$n/munge" "$RUNDIR/spool/$n"; done
    ports=$(free_ports 1) || fail_start "could not pick a free port"
    write_conf "$ports"

    export VBM_SLURM_INSTANCE=$DIR SLURM_CONF=$CONF
    start_munged ctld || fail_start "the controller's munged failed"
    /usr/sbin/slurmctld -f "$CONF" </dev/null >"$LOGDIR/slurmctld.stderr" 2>&1 || fail_start "slurmctld failed to start"
    for n in "${NODES[@]}"; do boot "$n" || fail_start "node $n did not boot"; done

    local deadline=$((SECONDS + TIMEOUT))
    while ((SECONDS < deadline)); do
        all_idle && break
        sleep 0.5
    done
    all_idle || fail_start "nodes not idle after ${TIMEOUT}s: $(node_states)"
    log "up: ${NODES[*]} idle on $NET.1-${#NODES[@]}, slurmctld on $NET.254:$ports, run dir $RUNDIR"
}

# -------------------------------------------------------------------- stop ---

cmd_stop() {   # best effort throughout: whatever is left of a failed start goes too
    local quiet=${1:-} n i pid
    set +e
    if [[ -f $CONF ]] && pid_alive "$(read_pid "$CTLD_PID")"; then
        SLURM_CONF=$CONF timeout 10 scancel --full --quiet >/dev/null 2>&1 || true
    fi
    for n in "${NODES[@]}"; do
        # shellcheck disable=SC2046
        kill -TERM $(ns_pids "$n") 2>/dev/null || true
    done
    for ((i = 0; i < 25; i++)); do
        pid=""
        for n in "${NODES[@]}"; do pid+=$(ns_pids "$n"); done
        [[ -z $pid ]] && break
        sleep 0.2
    done
    for n in "${NODES[@]}"; do kill_node "$n" || true; done
    # slurmctld and its munged (and anything else started with this cluster's marker).
    for pid in $(marked_pids); do
        kill -TERM "$pid" 2>/dev/null || true
    done
    for ((i = 0; i < 50; i++)); do
        [[ -z $(marked_pids) ]] && break
        sleep 0.2
    done
    for pid in $(marked_pids); do kill -KILL "$pid" 2>/dev/null || true; done
    if [[ -n $ID ]]; then
        for n in "${NODES[@]}" sw; do
            [[ -e /run/netns/$(ns_of "$n") ]] && ip netns del "$(ns_of "$n")" 2>/dev/null
        done
        # Deleting the switch namespace deletes the veth pair (asynchronously).
        ip link del "vbc${ID}h" >/dev/null 2>&1
    fi
    if [[ -n $RUNDIR && $RUNDIR == /tmp/vbmc-* && -d $RUNDIR ]]; then rm -rf -- "$RUNDIR"; fi
    rm -f "$STATE" "$DIR"/run/*.pid
    [[ -n $quiet ]] || log "stopped cluster in $DIR"
    set -e
    return 0
}

# ------------------------------------------------------------- the others ---

cmd_status() {
    [[ -s $STATE && -f $CONF ]] || return 1
    pid_alive "$(read_pid "$CTLD_PID")" || return 1
    local st n
    st=" $(node_states)"
    for n in "${NODES[@]}"; do
        [[ $st =~ \ $n=(idle|mixed|allocated|completing)\  ]] || return 1
    done
}

cmd_env() {
    [[ -s $STATE && -f $CONF ]] || die "no cluster in $DIR (start it first)"
    printf 'export SLURM_CONF=%q\n' "$CONF"
    printf 'export VBM_SLURM_DIR=%q\n' "$DIR"
    printf 'export VBM_CLUSTER_NET=%q\n' "$NET"
    printf 'export VBM_CLUSTER_NODES=%q\n' "${NODES[*]}"
}

cmd_exec() {
    local node=$1 pid
    shift
    known_node "$node" || die "unknown node '$node' (${NODES[*]})"
    pid=$(read_pid "$DIR/run/munged-$node.pid")
    pid_alive "$pid" || die "node $node is not running"
    exec nsenter --target "$pid" --net --uts --mount -- "$@"
}

(($# >= 2)) || usage
cmd=$1
[[ -n $2 ]] || usage
setup_paths "$2"
shift 2
case $cmd in
    start) (($# == 0)) || usage; cmd_start ;;
    stop) (($# == 0)) || usage; cmd_stop ;;
    env) (($# == 0)) || usage; cmd_env ;;
    status) if cmd_status; then echo up; else echo down; exit 1; fi ;;
    kill-node) (($# == 1)) || usage; kill_node "$1" ;;
    boot-node) (($# == 1)) || usage; boot "$1" || die "node $1 did not boot" ;;
    exec) (($# >= 2)) || usage; cmd_exec "$@" ;;
    *) usage ;;
esac
