#!/usr/bin/env bash
# kdswap against ParaView 5.11's pvbatch on the demo scene (ch2, MRI preset, 512², sample
# distance 1 voxel, opacity unit distance 1), 36-frame orbits, alternating in one run so both
# see the same machine. Needs `apt-get install paraview xvfb` (not part of setup.sh).
#   scripts/bench_vs_paraview.sh [--ranks 4] [--size 512] [--repeats 2] [--pv-ranks "1 2 4"]
set -euo pipefail
cd "$(dirname "$0")/.."
ranks=4 size=512 repeats=2 pv_ranks="1 2 4"
while [ $# -gt 0 ]; do
    case "$1" in
        --ranks) ranks=$2; shift 2 ;;
        --size) size=$2; shift 2 ;;
        --repeats) repeats=$2; shift 2 ;;
        --pv-ranks) pv_ranks=$2; shift 2 ;;
        *) echo "bench_vs_paraview.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
command -v pvbatch >/dev/null || { echo "bench_vs_paraview.sh: needs pvbatch (apt-get install paraview xvfb)" >&2; exit 1; }
[ -x build/kdswap ] || scripts/setup.sh
mkdir -p bench-out
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
for r in $(seq "$repeats"); do
    "${mpi[@]}" -np $((ranks + 1)) build/kdswap render --scene scenes/ch2.json --size "${size}x${size}" \
        --frames 36 --orbit 360 --out bench-out/kdswap.png --stats bench-out/kdswap-vs-pv.json --quiet \
        | grep "median total" | sed "s/^/kdswap $ranks render ranks: /"
    for np in $pv_ranks; do
        # mpirun forwards only its own variables: the X display must be named for every rank.
        log="bench-out/pvbatch-np$np.log"
        xvfb-run -a -s "-screen 0 1280x1024x24" "${mpi[@]}" -x DISPLAY -x XAUTHORITY -np "$np" \
            pvbatch scripts/pvbatch_ch2.py --size "$size" --frames 36 --out bench-out/pvbatch.png \
            >"$log" 2>&1 || true
        grep median "$log" | sed "s/^/pvbatch -np $np: /" || echo "pvbatch -np $np: failed (see $log)"
    done
done
