#!/usr/bin/env bash
# A cluster on one machine: N network namespaces ("nodes") kdn1..kdnN, each with its own
# hostname (a UTS namespace per launched command), joined by veth pairs to one bridge, so that
# Open MPI launches across them with its own rsh launcher and ranks on different nodes talk over
# TCP only (ranks of one node still share memory). Needs root and iproute2.
#
#   scripts/netcluster.sh up N [--rate RATE] [--delay DELAY]
#       makes the nodes; RATE (e.g. 1gbit, 100mbit) limits each node's link with a token
#       bucket (tc tbf); DELAY (e.g. 50us) adds latency where the kernel has tc netem (refused
#       with one line where it has not).
#   scripts/netcluster.sh down          removes every node and the bridge
#   scripts/netcluster.sh status        prints the nodes and their link settings
#   scripts/netcluster.sh mpirun [--nodes K] ARGS   runs `mpirun ARGS` across the nodes (the
#       first K of them): the hostfile (each node's slots: its share of this machine's cores, at
#       least 1), the launcher (this script's `agent`), TCP between nodes on the bridge's subnet
#   scripts/netcluster.sh agent NODE COMMAND...   Open MPI's plm_rsh_agent: runs COMMAND in
#       NODE's namespace with hostname NODE
#
# The state (hostfile, settings) is in /run/kdswap-netcluster. docs/cluster.md tells its use.
set -euo pipefail

state=/run/kdswap-netcluster
bridge=kdswapbr0
subnet=10.213.0
here=$(cd "$(dirname "$0")" && pwd)

die() { echo "netcluster.sh: $*" >&2; exit 2; }

node_count() { [ -f "$state/nodes" ] && cat "$state/nodes" || echo 0; }

cmd_down() {
    local n
    n=$(node_count)
    for ns in $(ip netns list 2>/dev/null | awk '/^kdn[0-9]+/ {print $1}'); do
        ip netns del "$ns"
    done
    ip link del "$bridge" 2>/dev/null || true
    rm -rf "$state"
    [ "$n" -gt 0 ] && echo "netcluster.sh: removed $n nodes" || true
}

cmd_up() {
    [ $# -ge 1 ] || die "up: expected the number of nodes, e.g. 'up 4'"
    local n=$1 rate="" delay=""
    shift
    [[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 64 ] ||
        die "up: the number of nodes must be 1 to 64, not '$n'"
    while [ $# -gt 0 ]; do
        case "$1" in
            --rate) rate=${2:?--rate needs a value such as 1gbit}; shift 2 ;;
            --delay) delay=${2:?--delay needs a value such as 50us}; shift 2 ;;
            *) die "up: unknown option '$1'; expected --rate RATE or --delay DELAY" ;;
        esac
    done
    [ "$(id -u)" -eq 0 ] || die "needs root (network namespaces)"
    command -v ip >/dev/null || die "needs iproute2 (ip)"
    cmd_down >/dev/null
    mkdir -p "$state"
    ip link add "$bridge" type bridge
    ip addr add "$subnet.1/24" dev "$bridge"
    ip link set "$bridge" up
    for i in $(seq 1 "$n"); do
        local ns=kdn$i
        ip netns add "$ns"
        ip netns exec "$ns" ip link set lo up
        ip link add "kdv$i" type veth peer name eth0 netns "$ns"
        ip link set "kdv$i" master "$bridge" up
        ip netns exec "$ns" ip addr add "$subnet.$((10 + i))/24" dev eth0
        ip netns exec "$ns" ip link set eth0 up
        if [ -n "$rate$delay" ]; then
            # Both directions: the node's own send queue and the bridge's port towards it.
            for side in "ip netns exec $ns tc qdisc add dev eth0 root" "tc qdisc add dev kdv$i root"; do
                if [ -n "$delay" ]; then
                    $side netem delay "$delay" ${rate:+rate "$rate"} 2>/dev/null ||
                        { cmd_down >/dev/null; die "up: --delay needs tc netem, which this kernel lacks"; }
                else
                    $side tbf rate "$rate" burst 256kb latency 50ms
                fi
            done
        fi
    done
    echo "$n" >"$state/nodes"
    echo "rate=${rate:-none} delay=${delay:-none}" >"$state/link"
    local slots=$(($(nproc) / n))
    [ "$slots" -ge 1 ] || slots=1
    for i in $(seq 1 "$n"); do echo "kdn$i slots=$slots"; done >"$state/hostfile"
    echo "netcluster.sh: $n nodes kdn1..kdn$n on $subnet.0/24, link rate ${rate:-unlimited}," \
         "delay ${delay:-none}"
}

cmd_status() {
    local n
    n=$(node_count)
    [ "$n" -gt 0 ] || { echo "netcluster.sh: no nodes (run 'up N')"; return 0; }
    echo "nodes $n: kdn1..kdn$n; $(cat "$state/link")"
    cat "$state/hostfile"
}

cmd_agent() {
    [ $# -ge 2 ] || die "agent: expected NODE COMMAND"
    local node=$1
    shift
    [[ "$node" =~ ^kdn[0-9]+$ ]] || die "agent: '$node' is not a node of this cluster (kdnN)"
    # Open MPI hands the command over as words of one shell line, as ssh would.
    exec ip netns exec "$node" unshare --uts /bin/sh -c 'hostname "$1" && shift && eval "$*"' \
        sh "$node" "$@"
}

cmd_mpirun() {
    local n hostfile=$state/hostfile
    n=$(node_count)
    [ "$n" -gt 0 ] || die "mpirun: no nodes (run 'up N' first)"
    if [ "${1:-}" = --nodes ]; then
        [[ "${2:-}" =~ ^[0-9]+$ ]] && [ "$2" -ge 1 ] && [ "$2" -le "$n" ] ||
            die "mpirun: --nodes must be 1 to $n (the nodes that are up), not '${2:-}'"
        hostfile=$state/hostfile.$2
        head -n "$2" "$state/hostfile" >"$hostfile"
        shift 2
    fi
    local root=()
    [ "$(id -u)" -eq 0 ] && root=(--allow-run-as-root)
    exec mpirun "${root[@]}" --hostfile "$hostfile" \
        --mca plm_rsh_agent "$here/netcluster.sh agent" --mca plm_rsh_no_tree_spawn 1 \
        --mca oob_tcp_if_include "$subnet.0/24" --mca btl_tcp_if_include "$subnet.0/24" \
        --mca btl self,vader,tcp "$@"
}

[ $# -ge 1 ] || die "expected up N, down, status, mpirun ARGS or agent NODE COMMAND"
command=$1
shift
case "$command" in
    up) cmd_up "$@" ;;
    down) cmd_down ;;
    status) cmd_status ;;
    agent) cmd_agent "$@" ;;
    mpirun) cmd_mpirun "$@" ;;
    *) die "unknown command '$command'; expected up, down, status, mpirun or agent" ;;
esac
