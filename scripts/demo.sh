#!/usr/bin/env bash
# Renders the default scene — the ch2 T1 MRI from mricron-data with the MRI preset (skin and
# brain) — with a host and 4 render ranks, writes demo.png and prints per-frame timings.
# Extra arguments go to `kdswap render` (e.g. --size 1024x1024 --frames 36 --orbit 360).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/kdswap ] || scripts/setup.sh
mpi=(mpirun --oversubscribe -np 5)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
"${mpi[@]}" build/kdswap render --scene scenes/ch2.json --out demo.png --stats demo-stats.json "$@"
echo "demo.sh: wrote demo.png and demo-stats.json"
