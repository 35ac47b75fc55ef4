#!/usr/bin/env bash
# What strokes cost a frame (docs/flow.md#strokes, docs/PERFORMANCE.md): the vorticity of
# abc:128 at 512², host + 4 render ranks (--bind-to none), alone and with 10^4 strokes, two
# alternating rounds of 12 frames of an orbit each; the figure is the median total of frames
# 2-11 (the first traces the strokes), the best round of each, and their ratio.
#   scripts/bench_strokes.sh [--strokes 10000] [--length 0.25]
set -euo pipefail
cd "$(dirname "$0")/.."
strokes=10000 length=0.25
while [ $# -gt 0 ]; do
    case "$1" in
        --strokes) strokes=$2; shift 2 ;;
        --length) length=$2; shift 2 ;;
        *) echo "bench_strokes.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
[ -x build/kdswap ] || scripts/setup.sh
export OMPI_MCA_rmaps_base_oversubscribe=1
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/tf.json" <<'JSON'
[{"Name": "vorticity", "RGBPoints": [0, 0.95, 0.93, 0.88, 5, 0.85, 0.75, 0.55, 10, 0.75, 0.35, 0.2],
  "Points": [0, 0, 0.5, 0, 5.5, 0, 0.5, 0, 10, 0.25, 0.5, 0]}]
JSON
median() {
    /usr/bin/python3 -c "import json,statistics,sys; t=[f['total_s'] for f in json.load(open(sys.argv[1]))['frames']]; print(statistics.median(t[2:]))" "$1"
}
declare -A best
for round in 1 2; do
    for case in volume strokes; do
        extra=()
        [ "$case" = strokes ] && extra=(--strokes "density:$strokes" --stroke-length "$length")
        mpirun -np 5 --bind-to none build/kdswap render --volume abc:128 --derive vorticity-magnitude \
            --tf "$tmp/tf.json" --size 512x512 --frames 12 --orbit 60 --quiet "${extra[@]}" \
            --stats "$tmp/$case.json" --out "$tmp/$case.png" >/dev/null 2>&1
        m=$(median "$tmp/$case.json")
        echo "round $round, $case: median frame $m s"
        if [ -z "${best[$case]:-}" ] || /usr/bin/python3 -c "import sys; sys.exit(0 if $m < ${best[$case]} else 1)"; then
            best[$case]=$m
        fi
    done
done
/usr/bin/python3 -c "v=${best[volume]}; s=${best[strokes]}; print(f'volume {v:.4f} s, with $strokes strokes {s:.4f} s: {s / v:.2f}x')"
