#!/usr/bin/env bash
# Per-phase medians over a 36-frame orbit for 1, 2, 4 and 8 render ranks, ch2 and a generated
# 512³ volume, 512² and 1024² images. Prints a markdown table (the one in docs/PERFORMANCE.md)
# and keeps each run's --stats JSON under bench-out/.
#   scripts/bench_render.sh [--frames K] [--ranks "1 2 4 8"] [--sizes "512 1024"]
#                           [--volumes "ch2 sphere:512"] [--bind none|core]
set -euo pipefail
cd "$(dirname "$0")/.."
frames=36 ranks="1 2 4 8" sizes="512 1024" volumes="ch2 sphere:512" bind=none
while [ $# -gt 0 ]; do
    case "$1" in
        --frames) frames=$2; shift 2 ;;
        --ranks) ranks=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --volumes) volumes=$2; shift 2 ;;
        --bind) bind=$2; shift 2 ;;
        *) echo "bench_render.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
[ -x build/kdswap ] || scripts/setup.sh
mkdir -p bench-out
mpi=(mpirun --oversubscribe --bind-to "$bind")
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
echo "| volume | render ranks | image | total | broadcast | render | composite | gather | write |"
echo "|---|---|---|---|---|---|---|---|---|"
for vol in $volumes; do
    case "$vol" in
        ch2) args=(--scene scenes/ch2.json) ;;
        *) args=(--volume "$vol" --tf presets/ct.json) ;;
    esac
    for n in $ranks; do
        for s in $sizes; do
            stats="bench-out/${vol//[:\/]/_}_n${n}_${s}.json"
            "${mpi[@]}" -np $((n + 1)) build/kdswap render "${args[@]}" --size "${s}x${s}" \
                --frames "$frames" --orbit 360 --out "bench-out/frame.png" --stats "$stats" \
                --quiet >/dev/null
            python3 - "$stats" "$vol" "$n" "$s" <<'PY'
import json, statistics, sys
path, vol, n, s = sys.argv[1:]
frames = json.load(open(path))["frames"]
def med(key):
    return statistics.median(f["phases"][key]["median"] for f in frames)
total = statistics.median(f["total_s"] for f in frames)
cells = [f"{total:.3f}"] + [f"{med(k):.4f}" for k in ("broadcast", "render", "composite", "gather", "write")]
print(f"| {vol} | {n} | {s}² | " + " | ".join(cells) + " |")
PY
        done
    done
done
