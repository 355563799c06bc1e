#!/usr/bin/env bash
# tests/slurm/test_slurm_multinode.sh — campaigns on a real three-node Slurm cluster
# (tools/slurm_cluster.sh: every node in its own network namespace, with its own
# address, hostname, munged and slurmd; one slurmctld), the archive on the shared
# file system (this machine's).
#
#   tests/slurm/test_slurm_multinode.sh [VIBROBED_BIN]
#
#   0. a one-node reference run of the test campaign (the quick campaign, shortened),
#      outside Slurm, with tools/env.sh (loopback only)
#   1. slurm/campaign.sbatch on 3 nodes, submitted from a shell with tools/env.sh
#      sourced: the job clears its loopback-only settings (no process of the job sees
#      them), Open MPI runs over TCP on the namespaces' network, the master on vbn1
#      and workers on all three nodes; bitwise equal to the reference.
#      Meanwhile, locks across nodes: held at its creation (a test pause), a second
#      sweep of the same archive from vbn3 is refused; held at its end, a resume from
#      vbn2 is refused
#   2. the same campaign again; mid-campaign vbn3 is killed (kill -9 of every process
#      in its namespace: slurmd, munged, orted, ranks). The job fails or requeues; the
#      node boots again and the campaign is resumed through sbatch: no case lost or
#      done twice (attempt rows), bitwise equal to the reference again
# Every wait is bounded; the exit trap stops the cluster (namespaces, daemons, files).
# Last line: "N passed, N failed"; exit status non-zero on any failure, 77 (skipped)
# when this machine cannot create network namespaces. Needs root.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BIN=${1:-${VIBROBED_BIN:-$ROOT/build/src/app/vibrobed}}
PY=${VIBROBED_PYTHON:-/usr/bin/python3}  # ctest passes the interpreter CMake found
CAMPAIGN_SBATCH=$ROOT/slurm/campaign.sbatch
KILLED=vbn3

# Network namespaces need root and CAP_NET_ADMIN/CAP_SYS_ADMIN (some containers lack them).
if ! command -v ip >/dev/null 2>&1; then
    echo "FAIL: no 'ip' command (package iproute2: tools/install_deps.sh --with-slurm)"
    exit 1
fi
probe=vbprobe-$$
if [[ $(id -u) -ne 0 ]] || ! ip netns add "$probe" 2>/dev/null; then
    echo "SKIP: cannot create network namespaces here (needs root with CAP_NET_ADMIN and CAP_SYS_ADMIN)"
    exit 77
fi
if ! nsenter --net="/run/netns/$probe" unshare --mount --propagation private --uts true 2>/dev/null; then
    ip netns del "$probe"
    echo "SKIP: cannot enter a network namespace with new mount and UTS namespaces here (needs CAP_SYS_ADMIN)"
    exit 77
fi
ip netns del "$probe"

HARNESS=$ROOT/tools/slurm_cluster.sh
# shellcheck source=tests/slurm/slurm_test_lib.sh
source "$ROOT/tests/slurm/slurm_test_lib.sh"
slurm_test_init vbslurm-multinode   # WORK; DIR: the cluster; OUT: campaigns, archives, job logs
REF_PID=""
# Every wait below is bounded; this bounds their sum, below ctest's 600 s, so that the exit
# trap (not ctest's kill) ends a stuck run and the cluster is cleaned up.
(
    sleep 540 >/dev/null 2>&1 &
    echo $! >"$WORK/watchdog-sleep.pid"
    wait $!
    echo "FAIL: the test ran out of its 540 s"
    kill -TERM $$
) &
WATCHDOG=$!
finish_hook() {
    kill "$WATCHDOG" 2>/dev/null   # first the watchdog, then its sleep (else it would fire)
    wait "$WATCHDOG" 2>/dev/null
    [[ -s $WORK/watchdog-sleep.pid ]] && kill "$(<"$WORK/watchdog-sleep.pid")" 2>/dev/null
    if [[ -n $REF_PID ]] && kill -0 "$REF_PID" 2>/dev/null; then kill "$REF_PID" 2>/dev/null; wait "$REF_PID" 2>/dev/null; fi
    # Open any test gate, so that a paused vibrobed cannot outlive the test for long.
    touch "$OUT/gate-create" "$OUT/gate-final" 2>/dev/null
}

check_archive() { PYTHONPATH="$ROOT/tests/common${PYTHONPATH:+:$PYTHONPATH}" VIBROBED=$BIN "$PY" "$ROOT/tests/slurm/archive_check.py" "$@"; }
status_field() {   # status_field ARCHIVE KEY: a field of `vibrobed status --json` (nothing if unreadable)
    "$BIN" status "$1" --json 2>/dev/null |
        "$PY" -c 'import json, sys; v = json.load(sys.stdin)[sys.argv[1]]; print(str(v).lower() if isinstance(v, bool) else v)' "$2" 2>/dev/null || true
}
done_at_least() { local n; n=$(status_field "$1" "done"); [[ -n $n ]] && ((n >= $2)); }   # done_at_least ARCHIVE N
on_node() { "$HARNESS" exec "$DIR" "$@"; }   # on_node NODE CMD...

# ------------------------------------------------------------ preconditions ---
echo "== preconditions"
if [[ -x $BIN ]]; then pass "vibrobed binary $BIN"; else fail "vibrobed binary '$BIN' not found"; exit 1; fi
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
if "$PY" -c 'import h5py' 2>/dev/null; then pass "$PY has h5py"; else fail "$PY cannot import h5py"; exit 1; fi

# The quick campaign (campaigns/quick.toml: its axes and seed), shortened to 2 replicas and 12 periods.
sed -e 's|^scene = "scenes/|scene = "'"$ROOT"'/campaigns/scenes/|' -e 's|^name = "quick"|name = "quick-multinode"|' \
    -e '/^output = /d' -e 's|^replicas = .*|replicas = 2|' -e 's|^"run.periods" = .*|"run.periods" = 12.0|' -e 's|^"run.transient_periods" = .*|"run.transient_periods" = 2|' \
    "$ROOT/campaigns/quick.toml" >"$OUT/quick.toml"
printf '%s\n' '"init.drag_time" = 10.0' '"init.free_settle_time" = 5.0' '"init.preshake_periods" = 0' >"$OUT/set-extra"
sed -i '/^"run.transient_periods"/r '"$OUT/set-extra" "$OUT/quick.toml"
CASES=16
if grep -q '^"run.periods" = 12.0' "$OUT/quick.toml" && grep -q '^"init.drag_time" = 10.0' "$OUT/quick.toml" && grep -q '^replicas = 2$' "$OUT/quick.toml" &&
    grep -q "^scene = \"$ROOT/campaigns/scenes/" "$OUT/quick.toml"; then
    pass "test campaign: campaigns/quick.toml with 12 periods and a shorter preparation ($CASES cases)"
else
    fail "could not derive the test campaign from campaigns/quick.toml"
    exit 1
fi

# The submitting shell is a workstation shell: tools/env.sh is sourced, as the README says.
# shellcheck source=/dev/null
source "$ROOT/tools/env.sh"
# shellcheck disable=SC2154  # set by tools/env.sh
check "the submitting shell has tools/env.sh's loopback settings" \
    [ "$OMPI_MCA_btl_tcp_if_include:$OMPI_MCA_oob_tcp_if_include" == "lo:lo" ]
unset VIBROBED_CHAIN VIBROBED_LAUNCHER VIBROBED_RANKS VIBROBED_GRACE VIBROBED_SIGNAL_LEAD SBATCH_SIGNAL \
    VIBROBED_CHAIN_COUNT VIBROBED_RERUN_CONTINUE VIBROBED_JOB_LIB VIBROBED_TEST_PAUSE 2>/dev/null || true

# ------------------------------------------------- 0. the one-node reference ---
echo "== 0. reference: one node, mpirun -n 3 outside Slurm (in the background)"
(timeout 300 mpirun -n 3 "$BIN" sweep "$OUT/quick.toml" --out "$OUT/ref.h5" >"$OUT/ref.log" 2>&1) &
REF_PID=$!

# ------------------------------------------------------------------ start ---
echo "== start the cluster (in $DIR)"
start_harness
NET=$VBM_CLUSTER_NET
check "three nodes idle: $(sinfo -h -N -o '%N=%T' | tr '\n' ' ')" [ "$(sinfo -h -N -o '%N=%T' | sort | tr '\n' ' ')" == "vbn1=idle vbn2=idle vbn3=idle " ]
cd "$OUT"

# The site's setup, as a cluster's VIBROBED_SETUP file would have it: MPI over the
# nodes' network. Root is allowed on the mpirun command line, not by a variable.
cat >"$OUT/site.sh" <<EOF
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_pml=ob1
export OMPI_MCA_btl_tcp_if_include=$NET.0/24 OMPI_MCA_oob_tcp_if_include=$NET.0/24
EOF
export VIBROBED_SETUP=$OUT/site.sh
export VIBROBED_LAUNCHER_ARGS="--allow-run-as-root --map-by node"
# The jobs' vibrobed: records the MPI settings every one of its processes sees.
mkdir -p "$OUT/env" "$OUT/bin"
cat >"$OUT/bin/vibrobed" <<EOF
#!/bin/bash
{ echo "host=\$(hostname) rank=\${OMPI_COMM_WORLD_RANK:-none} \$1"; env | grep -E '^OMPI_(ALLOW|MCA_)' | sort; } >"$OUT/env/\$(hostname).\$\$"
exec "$BIN" "\$@"
EOF
chmod +x "$OUT/bin/vibrobed"
export VIBROBED_BIN=$OUT/bin/vibrobed

if wait "$REF_PID"; then pass "reference run: $(tail -n 2 "$OUT/ref.log" | head -n 1)"; else fail "reference run"; diagnose "$OUT/ref.log"; exit 1; fi
REF_PID=""

# ------------------------------------------- 1. three nodes, locks across nodes ---
echo "== 1. campaign.sbatch on 3 nodes (4 ranks: master on vbn1, a worker on each node)"
t=$SECONDS
j=$(VIBROBED_TEST_PAUSE="create=$OUT/gate-create,finalise=$OUT/gate-final" \
    sbatch --parsable -N 3 -n 3 -J vb-multi -o "$OUT/multi.log" "$CAMPAIGN_SBATCH" quick.toml multi.h5)
if wait_until 120 test -e "$OUT/multi.h5.partial"; then
    pass "job $j holds the lock and is creating multi.h5 on vbn1 ($((SECONDS - t)) s)"
    # A second sweep of the same archive, from another node, while the first holds the lock.
    rc=0
    on_node vbn3 timeout 120 mpirun -n 2 "$BIN" sweep "$OUT/quick.toml" --out "$OUT/multi.h5" >"$OUT/second-sweep.log" 2>&1 || rc=$?
    check "a second sweep of multi.h5 from vbn3 is refused (exit $rc, want 2)" [ "$rc" == 2 ]
    check "vbn3's sweep says the archive is in use: $(grep -m1 -o 'is in use by another vibrobed run' "$OUT/second-sweep.log" || true)" \
        grep -q "archive '$OUT/multi.h5' is in use by another vibrobed run" "$OUT/second-sweep.log"
else
    fail "job $j did not start creating multi.h5 within 120 s"
    diagnose "$OUT/multi.log"
fi
touch "$OUT/gate-create"
if wait_until 240 done_at_least "$OUT/multi.h5" "$CASES"; then
    pass "job $j ran the $CASES cases ($((SECONDS - t)) s); it waits at its end, holding the lock"
    rc=0
    on_node vbn2 timeout 120 mpirun -n 2 "$BIN" resume "$OUT/multi.h5" >"$OUT/second-resume.log" 2>&1 || rc=$?
    check "a resume of multi.h5 from vbn2 meanwhile is refused (exit $rc, want 2)" [ "$rc" == 2 ]
    check "vbn2's resume says the archive is in use" grep -q "is in use by another vibrobed run" "$OUT/second-resume.log"
else
    fail "job $j did not finish its cases within 240 s"
    diagnose "$OUT/multi.log"
fi
touch "$OUT/gate-final"
if wait_grep "$OUT/multi.log" 'vibrobed exited [0-9]+' 120 && wait_gone "$j" 60; then
    check "job $j: vibrobed exited 0 ($((SECONDS - t)) s)" grep -q 'vibrobed exited 0: campaign complete' "$OUT/multi.log"
else
    fail "job $j did not finish"
    diagnose "$OUT/multi.log"
fi
check "the job ran mpirun with 4 ranks across the allocation" \
    grep -q 'archive is absent: mpirun -n 4 --allow-run-as-root --map-by node .* sweep ' "$OUT/multi.log"
check "the job cleared the loopback settings copied from the submitting shell" \
    grep -q 'cleared workstation-only settings .*OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo' "$OUT/multi.log"
check "the job cleared root permission and oversubscription from the submitting shell" \
    grep -q 'cleared workstation-only settings .*OMPI_ALLOW_RUN_AS_ROOT OMPI_ALLOW_RUN_AS_ROOT_CONFIRM OMPI_MCA_rmaps_base_oversubscribe' "$OUT/multi.log"
# What the job's processes saw (the batch shell's vibrobed status, and every rank).
records=$(find "$OUT/env" -type f | wc -l)
ranks_seen=$(cat "$OUT"/env/* 2>/dev/null | grep -c ' rank=[0-9]' || true)
check "recorded the environment of $records vibrobed process(es), $ranks_seen of them MPI ranks" [ "$ranks_seen" -ge 4 ]
check "no process of the job saw an interface list of loopback only" \
    [ -z "$(cat "$OUT"/env/* | grep -E '^OMPI_MCA_(btl|oob)_tcp_if_include=(lo|127\.)' || true)" ]
check "no process of the job saw OMPI_ALLOW_RUN_AS_ROOT" [ -z "$(cat "$OUT"/env/* | grep '^OMPI_ALLOW_RUN_AS_ROOT' || true)" ]
check "every rank used the nodes' network $NET.0/24 (the site setup)" \
    [ "$(grep -l ' rank=[0-9]' "$OUT"/env/* | xargs grep -L "^OMPI_MCA_btl_tcp_if_include=$NET.0/24" | wc -l)" == 0 ]
check "ranks ran on all three nodes: $(grep -h -o '^host=[^ ]* rank=[0-9]*' "$OUT"/env/* | sort | tr '\n' ' ')" \
    [ "$(grep -h ' rank=[0-9]' "$OUT"/env/* | grep -o '^host=[^ ]*' | sort -u | tr '\n' ' ')" == "host=vbn1 host=vbn2 host=vbn3 " ]
check "the master (rank 0) ran on vbn1" grep -qh '^host=vbn1 rank=0 ' "$OUT"/env/*
if r=$(check_archive hosts "$OUT/multi.h5"); then
    check "cases were done by workers on every node: $r" [ "$r" == "vbn1 vbn2 vbn3" ]
fi
if r=$(check_archive compare "$OUT/multi.h5" "$OUT/ref.h5"); then pass "3 nodes vs one node: $r"; else fail "3 nodes vs one node: $r"; fi
if r=$(check_archive attempts "$OUT/multi.h5"); then pass "attempts: $r"; else fail "attempts: $r"; fi
check "multi.h5: /runs is sweep:0" [ "$(check_archive runs "$OUT/multi.h5")" == "sweep:0" ]

# ------------------------------------------------- 2. a node dies mid-campaign ---
echo "== 2. campaign.sbatch on 3 nodes; $KILLED is killed mid-campaign"
t=$SECONDS
rm -f "$OUT/gate-create" "$OUT/gate-final"
j=$(VIBROBED_TEST_PAUSE="create=$OUT/gate-create" \
    sbatch --parsable -N 3 -n 3 -J vb-kill -o "$OUT/kill.log" "$CAMPAIGN_SBATCH" quick.toml kill.h5)
killed_at=""
if wait_until 120 test -e "$OUT/kill.h5.partial"; then
    touch "$OUT/gate-create"
    # The moment the first case is done: most of the campaign is still to run.
    if wait_until 240 done_at_least "$OUT/kill.h5" 1; then
        before=$(status_field "$OUT/kill.h5" "done")
        "$HARNESS" kill-node "$DIR" "$KILLED"
        killed_at=$SECONDS
        after=$(status_field "$OUT/kill.h5" "done")
        check "killed $KILLED with $before of $CASES cases done ($after when its processes were gone)" \
            test "${after:-$CASES}" -lt "$CASES"
        check "no process left in $KILLED's namespace" [ -z "$(ip netns pids "vbc$(sed -n 's/^ID=//p' "$DIR/cluster.env")-$KILLED")" ]
    else
        fail "job $j: no case done within 240 s"
        diagnose "$OUT/kill.log"
    fi
else
    fail "job $j did not start creating kill.h5 within 120 s"
    diagnose "$OUT/kill.log"
fi
touch "$OUT/gate-create"
# The job's first run ends: the launcher loses the node's daemon, or slurmctld the node.
reaction=""
if [[ -n $killed_at ]] && wait_until 150 grep -Eq 'restart 0\]: (vibrobed|launcher) exited|requeueing' "$OUT/kill.log"; then
    reaction=$(grep -E 'restart 0\]: (vibrobed|launcher) exited|requeueing' "$OUT/kill.log" | sed 's/^.*]: //' | tr '\n' ';')
    pass "job $j reacted $((SECONDS - killed_at)) s after the kill: $reaction"
elif [[ -n $killed_at ]]; then
    st=$(job_state "$j")
    note "the batch script did not report (job state '$st')"
    reaction=$st
fi
not_running() { [[ $(job_state "$1") != RUNNING ]]; }
[[ -z $killed_at ]] || wait_until 120 not_running "$j" || true
st=$(job_state "$j")
if [[ -z $killed_at ]]; then
    fail "no node was killed: the rest of part 2 cannot pass"
elif [[ $reaction == *requeueing* || $st =~ ^(PENDING|REQUEUED|REQUEUE_HOLD|COMPLETING|FAILED|NODE_FAIL)$ ]]; then
    pass "job $j failed or was requeued (state now '${st:-gone}', log: ${reaction:-nothing})"
else
    fail "job $j neither failed nor was requeued (state '${st:-gone}', log: ${reaction:-nothing})"
    diagnose "$OUT/kill.log"
fi
# The node comes back (as after a reboot), and the campaign continues.
if "$HARNESS" boot-node "$DIR" "$KILLED" && wait_until 90 bash -c "sinfo -h -n $KILLED -o %T | grep -Eq '^(idle|mixed|allocated)'"; then
    pass "$KILLED booted again ($(sinfo -h -n "$KILLED" -o %T))"
else
    fail "$KILLED did not come back: $(sinfo -h -n "$KILLED" -o '%T %E' 2>&1)"
    diagnose "$OUT/kill.log"
fi
if [[ -n $(job_state "$j") && $(job_state "$j") != COMPLETED ]]; then
    note "job $j is $(job_state "$j"): its next run resumes the archive"
    resume_log=$OUT/kill.log
    wait_grep "$resume_log" 'restart [1-9]\]: vibrobed exited [0-9]+' 300 || true
else
    note "job $j is gone: submitting campaign.sbatch again to resume"
    resume_log=$OUT/kill-resume.log
    j2=$(sbatch --parsable -N 3 -n 3 -J vb-resume -o "$resume_log" "$CAMPAIGN_SBATCH" quick.toml kill.h5)
    wait_grep "$resume_log" 'vibrobed exited [0-9]+' 300 || true
    wait_gone "$j2" 30 || true
fi
if grep -Eq 'archive is incomplete: mpirun -n 4 .* resume .*kill.h5' "$resume_log" &&
    grep -q 'vibrobed exited 0: campaign complete' "$resume_log"; then
    pass "resumed through sbatch to completion ($((SECONDS - t)) s)"
else
    fail "no completed resume in $resume_log"
    diagnose "$resume_log"
fi
check "kill.h5: status complete, $CASES done, 0 failed" \
    [ "$(status_field "$OUT/kill.h5" complete):$(status_field "$OUT/kill.h5" "done"):$(status_field "$OUT/kill.h5" failed)" == "true:$CASES:0" ]
if r=$(check_archive attempts "$OUT/kill.h5"); then pass "no case lost or done twice: $r"; else fail "attempts: $r"; fi
r=$(check_archive runs "$OUT/kill.h5" || true)
check "kill.h5: /runs ends with a resume that exited 0: $r" bash -c "[[ '$r' =~ ^sweep:[0-9-]+(\ resume:[0-9-]+)*\ resume:0$ ]]"
if r=$(check_archive compare "$OUT/kill.h5" "$OUT/ref.h5"); then pass "killed node, resumed vs one node: $r"; else fail "killed node, resumed vs one node: $r"; fi

# ------------------------------------------------------------------- stop ---
echo "== stop"
cd "$WORK"
ns_id=$(sed -n 's/^ID=//p' "$DIR/cluster.env" 2>/dev/null || true)
t=$SECONDS
if "$HARNESS" stop "$DIR"; then pass "cluster stop ($((SECONDS - t)) s)"; else fail "cluster stop"; fi
check "no namespace of the cluster left" [ -z "$(compgen -G "/run/netns/vbc$ns_id-*" || true)" ]
check "no process of the cluster left" \
    [ -z "$(for d in /proc/[0-9]*; do { tr '\0' '\n' <"$d/environ"; } 2>/dev/null | grep -qxF "VBM_SLURM_INSTANCE=$DIR" && echo "${d#/proc/}"; done)" ]
