#!/usr/bin/env bash
# Renders the default scene — the ch2 T1 MRI from mricron-data with the MRI preset (skin and
# brain) — with a host and 4 render ranks, writes demo.png and prints per-frame timings.
# `scripts/demo.sh SCENE` renders scenes/SCENE.json instead, to SCENE.png (e.g. mri-atlas: ch2
# as context, the aal atlas inside the brain mask, a cut that opens the head; double-gyre: a
# time-varying flow over 20 frames with temporal enhancement; docs/fusion.md).
# Extra arguments go to `kdswap render` (e.g. --size 1024x1024 --frames 36 --orbit 360).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/kdswap ] || scripts/setup.sh
scene=ch2 out=demo
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
    scene=$1 out=$1
    shift
    [ -f "scenes/$scene.json" ] || { echo "demo.sh: no scene scenes/$scene.json" >&2; exit 2; }
fi
# The double gyre's data are generated (scripts/make_double_gyre.py), not shipped.
if [ "$scene" = double-gyre ] && [ ! -f build/data/double-gyre.nii ]; then
    mkdir -p build/data
    scripts/make_double_gyre.py build/data/double-gyre.nii
fi
mpi=(mpirun --oversubscribe -np 5)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
"${mpi[@]}" build/kdswap render --scene "scenes/$scene.json" --out "$out.png" \
    --stats "$out-stats.json" "$@"
echo "demo.sh: wrote $out.png and $out-stats.json"
