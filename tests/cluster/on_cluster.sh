#!/usr/bin/env bash
# The ctest label `cluster`: runs COMMAND with NODES network-namespace nodes up
# (scripts/netcluster.sh), the host tests' launcher set to run across them
# (KDSWAP_TEST_MPIEXEC), and checks afterwards that every node's link carried the job's traffic
# (at least 64 KiB each way), so that a run that stayed on one node cannot pass. Skipped (77)
# without root or network namespaces. Usage: on_cluster.sh NODES COMMAND...
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
netcluster=$here/scripts/netcluster.sh
nodes=$1
shift
[ "$(id -u)" -eq 0 ] || { echo "on_cluster.sh: needs root (network namespaces): skipped"; exit 77; }
unshare --net true 2>/dev/null || { echo "on_cluster.sh: no network namespaces here: skipped"; exit 77; }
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
