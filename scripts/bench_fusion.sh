#!/usr/bin/env bash
# Several volumes and time steps (docs/PERFORMANCE.md, "Several volumes and time series"):
#  1. one process, ch2 at 512²: the single-volume path (pre-integrated, the default; and post)
#     against 2 and 3 fused volumes (ch2 + ch2bet, + the aal atlas as a label map) and 2 with the
#     second hidden — `kdswap bench render`, median of 7 timed renders each;
#  2. host + 4 render ranks, the double gyre (scripts/make_double_gyre.py) with temporal
#     enhancement: 8 frames that each change the time step against 8 still ones, median frame.
set -euo pipefail
cd "$(dirname "$0")/.."
T=/usr/share/mricron/templates
out=build/bench-fusion
mkdir -p "$out"
bench() {
    build/kdswap bench render --volume $T/ch2.nii.gz --tf mri --size 512x512 --variants default \
        --timed 7 "$@" | awk '/raycast as given/ {print $4, $5}'
}
printf '%-44s %10s %10s\n' "ray casting, 512², one process" "median s" "best s"
printf '%-44s %10s %10s\n' "1 volume (pre-integrated, default)" $(bench)
printf '%-44s %10s %10s\n' "1 volume, post" $(bench --classification post)
printf '%-44s %10s %10s\n' "2 fused (ch2 + ch2bet)" $(bench --volume $T/ch2bet.nii.gz --tf mri)
printf '%-44s %10s %10s\n' "2 fused, the second hidden" $(bench --volume $T/ch2bet.nii.gz --tf mri --hidden)
printf '%-44s %10s %10s\n' "3 fused (+ aal labels)" \
    $(bench --volume $T/ch2bet.nii.gz --tf mri --volume $T/aal.nii.gz --label)

mkdir -p build/data
[ -f build/data/double-gyre.nii ] || scripts/make_double_gyre.py build/data/double-gyre.nii
mpi=(mpirun --oversubscribe --bind-to none -np 5)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
for per in 0 1; do
    "${mpi[@]}" build/kdswap render --scene scenes/double-gyre.json --frames 8 \
        --time-per-frame $per --quiet --out "$out/gyre_$per.png" --stats "$out/gyre_$per.json"
done
/usr/bin/python3 - "$out" <<'PY'
import json, statistics, sys
for per, what in ((0, "still (the same step every frame)"), (1, "a new time step every frame")):
    frames = json.load(open(f"{sys.argv[1]}/gyre_{per}.json"))["frames"][1:]  # after the first
    total = statistics.median(f["total_s"] for f in frames)
    render = statistics.median(f["phases"]["render"]["max"] for f in frames)
    print(f"double gyre, host + 4 render ranks, {what}: median frame {total:.3f} s, "
          f"render (slowest rank) {render:.3f} s")
PY
