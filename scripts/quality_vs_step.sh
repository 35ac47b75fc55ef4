#!/usr/bin/env bash
# Image quality against the step: a scene rendered at steps 1 and 0.5 (in units of the scene's
# sample distance) against the same method and classification at 1/8, on a host and 4 render
# ranks, float EXR, compared with `kdswap compare` (PSNR over RGBA, peak 1).
#   scripts/quality_vs_step.sh [--scene scenes/ch2.json] [--method raycast] [extra render flags]
# Prints one markdown row per classification; images under bench-out/quality/.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=scenes/ch2.json method=raycast extra=()
while [ $# -gt 0 ]; do
    case "$1" in
        --scene) scene=$2; shift 2 ;;
        --method) method=$2; shift 2 ;;
        *) extra+=("$1"); shift ;;
    esac
done
[ -x build/kdswap ] || scripts/setup.sh
out=bench-out/quality
mkdir -p "$out"
mpi=(mpirun --oversubscribe --bind-to none -np 5)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
# The scene's own step (render.sample_distance, else the smallest voxel spacing: 1 for ch2).
base=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('render', {}).get('sample_distance', 1.0))" "$scene")
echo "| scene | method | classification | step 1 vs 1/8 | step 0.5 vs 1/8 |"
echo "|---|---|---|---|---|"
for cls in pre post; do
    row="| $(basename "$scene") | $method | $cls"
    for f in 0.125 1 0.5; do
        step=$(/usr/bin/python3 -c "print($base * $f)")
        "${mpi[@]}" build/kdswap render --scene "$scene" --method "$method" --classification "$cls" \
            --sample-distance "$step" "${extra[@]}" --out "$out/$method-$cls-$f.exr" --quiet >/dev/null
        if [ "$f" != 0.125 ]; then
            line=$(build/kdswap compare "$out/$method-$cls-$f.exr" "$out/$method-$cls-0.125.exr")
            row+=" | ${line%%,*}"
        fi
    done
    echo "$row |"
done
