#!/usr/bin/env bash
# The ctest label `cluster`: runs COMMAND with NODES network-namespace nodes up
# (scripts/netcluster.sh), the host tests' launcher set to run across them
# (KDSWAP_TEST_MPIEXEC), and checks afterwards that every node's link carried the job's traffic
# (at least 64 KiB each way), so that a run that stayed on one node cannot pass. Skipped (77)
# without root or network namespaces; with KDSWAP_REQUIRE_ALL=1 (CI) that fails instead.
# Usage: on_cluster.sh NODES COMMAND...
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
netcluster=$here/scripts/netcluster.sh
nodes=$1
shift
skip() {
    if [ "${KDSWAP_REQUIRE_ALL:-0}" = 1 ]; then
        echo "on_cluster.sh: FAIL: $1 (KDSWAP_REQUIRE_ALL=1)"
        exit 1
    fi
    echo "on_cluster.sh: $1: skipped"
    exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root (network namespaces)"
unshare --net true 2>/dev/null || skip "no network namespaces here"
"$netcluster" up "$nodes"
trap '"$netcluster" down >/dev/null' EXIT
export KDSWAP_TEST_MPIEXEC="$netcluster mpirun --oversubscribe"
export OMPI_MCA_rmaps_base_oversubscribe=1
status=0
"$@" || status=$?
for i in $(seq 1 "$nodes"); do
    rx=$(cat "/sys/class/net/kdv$i/statistics/rx_bytes")
    tx=$(cat "/sys/class/net/kdv$i/statistics/tx_bytes")
    echo "on_cluster.sh: node kdn$i sent $rx bytes and received $tx over its link"
    if [ "$rx" -lt 65536 ] || [ "$tx" -lt 65536 ]; then
        echo "on_cluster.sh: node kdn$i carried less than 64 KiB: the job did not span the nodes" >&2
        status=1
    fi
done
exit "$status"
