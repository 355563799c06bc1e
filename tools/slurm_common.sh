# tools/slurm_common.sh — what the private test Slurm harnesses share (sourced by
# tools/slurm_local.sh, one node, and tools/slurm_cluster.sh, three nodes in
# network namespaces): paths, pid files, free ports, the Debian packages.
# The sourcing script defines die and log, and PACKAGES.

# Absolute path without requiring the path to exist yet.
abspath() {
    case "$1" in
        /*) printf '%s\n' "$1" ;;
        *) printf '%s/%s\n' "$(pwd -P)" "$1" ;;
    esac
}

pid_alive() { [[ -n "${1:-}" ]] && kill -0 "$1" 2>/dev/null; }

read_pid() {   # read_pid FILE -> prints pid or nothing
    [[ -s "$1" ]] || return 0
    local p
    p=$(tr -dc '0-9' <"$1" || true)
    [[ -n "$p" ]] && printf '%s\n' "$p"
    return 0
}

# free_ports N -> N distinct free TCP ports, one a line (bindable on 127.0.0.1 and 0.0.0.0
# of this network namespace).
free_ports() {
    local n=$1 py
    py=$(command -v python3 || true)
    [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
    [[ -n "$py" ]] || die "python3 is needed to pick free ports"
    "$py" - "$n" <<'EOF'
import random, socket, sys
n = int(sys.argv[1])
avoid = set(range(6815, 6830))          # Slurm defaults and neighbours
found = []
rng = random.Random()
for _ in range(2000):
    p = rng.randrange(20000, 32000)     # below the usual ephemeral range
    if p in avoid or p in found:
        continue
    ok = True
    for host in ("127.0.0.1", "0.0.0.0"):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            s.bind((host, p))
        except OSError:
            ok = False
        finally:
            s.close()
        if not ok:
            break
    if ok:
        found.append(p)
        if len(found) == n:
            break
if len(found) < n:
    sys.exit("could not find %d free ports" % n)
print("\n".join(map(str, found)))
EOF
}

ensure_packages() {
    local missing=() p
    for p in "${PACKAGES[@]}"; do
        if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
            missing+=("$p")
        fi
    done
    ((${#missing[@]} == 0)) && return 0
    [[ $(id -u) -eq 0 ]] || die "packages missing (${missing[*]}) and not root to install them"
    log "installing ${missing[*]}"
    local aptlog
    aptlog=$(mktemp /tmp/vbm-apt.XXXXXX)
    if ! DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        "${missing[@]}" >"$aptlog" 2>&1; then
        log "apt-get install failed; running apt-get update and retrying"
        if ! { DEBIAN_FRONTEND=noninteractive apt-get update &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
                "${missing[@]}"; } >>"$aptlog" 2>&1; then
            tail -n 30 "$aptlog" >&2
            rm -f "$aptlog"
            die "could not install ${missing[*]}"
        fi
    fi
    rm -f "$aptlog"
    # The packages' maintainer scripts may have started the stock daemons
    # (policy-rc.d usually prevents it).  We do not touch them: our instance
    # uses its own socket and ports.
}

