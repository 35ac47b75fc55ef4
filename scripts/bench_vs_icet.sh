#!/usr/bin/env bash
# kdswap's compositor against IceT 2.2 (ParaView 5.11's) on the same images in the same run:
# P = 2, 4, 8 compositing ranks; rgba8 and rgba32f; k-d brick footprints and dense; 512² and
# 1024²; median of 11 frames each. Prints a markdown table (docs/PERFORMANCE.md). With
# --repeat N each row runs N times (N processes, placed afresh by the scheduler each time) and
# shows the medians of the N runs (kdswap/IceT: the median of the N ratios) and the ratios'
# range: where ranks outnumber cores one run's ratio varies by up to 2x.
# Needs a kdswap built with IceT: scripts/setup.sh --with-icet.
#   scripts/bench_vs_icet.sh [--kdswap build/kdswap] [--ranks "2 4 8"] [--sizes "512 1024"]
#                            [--formats "rgba8 rgba32f"] [--fills "kd dense"] [--strategy binary-swap]
#                            [--no-shared]   (kdswap by messages only, as between nodes)
#                            [--half-messages] (kdswap's messages carry rgba32f colours as half
#                                             floats; IceT's stay float: say so beside the figure)
#                            [--repeat N]    (N runs a row: medians, and the ratios' range)
#                            [--netcluster]  (across scripts/netcluster.sh's nodes, one rank a
#                                             node: bring up at least max(--ranks) nodes first)
set -euo pipefail
cd "$(dirname "$0")/.."
kdswap=build/kdswap ranks="2 4 8" sizes="512 1024" formats="rgba8 rgba32f" fills="kd dense"
strategy=binary-swap shared=--shared half="" netcluster=0 repeat=1
while [ $# -gt 0 ]; do
    case "$1" in
        --kdswap) kdswap=$2; shift 2 ;;
        --ranks) ranks=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --formats) formats=$2; shift 2 ;;
        --fills) fills=$2; shift 2 ;;
        --strategy) strategy=$2; shift 2 ;;
        --no-shared) shared=--no-shared; shift ;;
        --half-messages) half=--half-messages; shift ;;
        --netcluster) netcluster=1; shift ;;
        --repeat) repeat=$2; shift 2 ;;
        *) echo "bench_vs_icet.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
mkdir -p bench-out
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
# Across the namespace nodes: rank i on node i (every round and the gather over the links).
[ "$netcluster" -eq 1 ] && mpi=(scripts/netcluster.sh mpirun --oversubscribe --bind-to none --map-by node)
range="" rule=""
[ "$repeat" -gt 1 ] && range=" ratio range ($repeat runs) |" rule="---|"
echo "| P | size | format | fill | kdswap ms | IceT ms | kdswap/IceT |$range ideal ms | kdswap/ideal | kdswap bytes/rank | IceT bytes/rank | IceT strategy |"
echo "|---|---|---|---|---|---|---|$rule---|---|---|---|---|"
for fill in $fills; do
  for format in $formats; do
    for s in $sizes; do
      for p in $ranks; do
        jsons=()
        for run in $(seq "$repeat"); do
            json="bench-out/icet_${fill}_${format}_${s}_p${p}_run${run}.json"
            "${mpi[@]}" -np "$p" "$kdswap" bench composite --fill "$fill" --format "$format" \
                --size "${s}x${s}" --frames 11 --strategy "$strategy" "$shared" $half --vs-icet \
                --check --json "$json" >/dev/null
            jsons+=("$json")
        done
        /usr/bin/python3 - "$p" "$s" "$format" "$fill" "${jsons[@]}" <<'PY'
import json, statistics, sys
p, s, fmt, fill = sys.argv[1:5]
runs = [json.load(open(path)) for path in sys.argv[5:]]
med = statistics.median
ms = med(j["median_ms"] for j in runs)
ice = med(j["icet"]["median_ms"] for j in runs)
ideal = med(j["ideal_ms"] for j in runs)
ratios = sorted(j["median_ms"] / j["icet"]["median_ms"] for j in runs)
last = runs[-1]
spread = f" {ratios[0]:.2f}–{ratios[-1]:.2f} |" if len(runs) > 1 else ""
print(f"| {p} | {s}² | {fmt} | {fill} | {ms:.3f} | {ice:.3f} | {med(ratios):.2f} |{spread} "
      f"{ideal:.3f} | {ms / ideal:.2f} | {last['bytes_per_rank']:.0f} | "
      f"{last['icet']['bytes_per_rank']:.0f} | {last['icet']['strategy']} |")
PY
      done
    done
  done
done
