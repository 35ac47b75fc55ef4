#!/usr/bin/env bash
# kdswap's compositor against IceT 2.2 (ParaView 5.11's) on the same images in the same run:
# P = 2, 4, 8 compositing ranks; rgba8 and rgba32f; k-d brick footprints and dense; 512² and
# 1024²; median of 11 frames each. Prints a markdown table (docs/PERFORMANCE.md).
# Needs a kdswap built with IceT: scripts/setup.sh --with-icet.
#   scripts/bench_vs_icet.sh [--kdswap build/kdswap] [--ranks "2 4 8"] [--sizes "512 1024"]
#                            [--formats "rgba8 rgba32f"] [--fills "kd dense"] [--strategy binary-swap]
#                            [--no-shared]   (kdswap by messages only, as between nodes)
#                            [--half-messages] (kdswap's messages carry rgba32f colours as half
#                                             floats; IceT's stay float: say so beside the figure)
#                            [--netcluster]  (across scripts/netcluster.sh's nodes, one rank a
#                                             node: bring up at least max(--ranks) nodes first)
set -euo pipefail
cd "$(dirname "$0")/.."
kdswap=build/kdswap ranks="2 4 8" sizes="512 1024" formats="rgba8 rgba32f" fills="kd dense"
strategy=binary-swap shared=--shared half="" netcluster=0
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
        *) echo "bench_vs_icet.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
mkdir -p bench-out
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
# Across the namespace nodes: rank i on node i (every round and the gather over the links).
[ "$netcluster" -eq 1 ] && mpi=(scripts/netcluster.sh mpirun --oversubscribe --bind-to none --map-by node)
echo "| P | size | format | fill | kdswap ms | IceT ms | kdswap/IceT | ideal ms | kdswap/ideal | kdswap bytes/rank | IceT bytes/rank | IceT strategy |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for fill in $fills; do
  for format in $formats; do
    for s in $sizes; do
      for p in $ranks; do
        json="bench-out/icet_${fill}_${format}_${s}_p${p}.json"
        "${mpi[@]}" -np "$p" "$kdswap" bench composite --fill "$fill" --format "$format" \
            --size "${s}x${s}" --frames 11 --strategy "$strategy" "$shared" $half --vs-icet --check --json "$json" \
            >/dev/null
        /usr/bin/python3 - "$json" "$p" "$s" "$format" "$fill" <<'PY'
import json, sys
path, p, s, fmt, fill = sys.argv[1:]
j = json.load(open(path))
ice = j["icet"]
print(f"| {p} | {s}² | {fmt} | {fill} | {j['median_ms']:.3f} | {ice['median_ms']:.3f} | "
      f"{j['median_ms'] / ice['median_ms']:.2f} | {j['ideal_ms']:.3f} | {j['median_ms'] / j['ideal_ms']:.2f} | "
      f"{j['bytes_per_rank']:.0f} | {ice['bytes_per_rank']:.0f} | {ice['strategy']} |")
PY
      done
    done
  done
done
