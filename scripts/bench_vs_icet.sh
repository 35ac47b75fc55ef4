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
#                            [--single-copy "cma none"] (Open MPI's on-node transfers of large
#                                             messages: each run tries every mechanism named and
#                                             each side is timed at its best; "cma" alone with
#                                             --netcluster, where ranks share no node)
#                            [--netcluster]  (across scripts/netcluster.sh's nodes, one rank a
#                                             node: bring up at least max(--ranks) nodes first)
set -euo pipefail
cd "$(dirname "$0")/.."
kdswap=build/kdswap ranks="2 4 8" sizes="512 1024" formats="rgba8 rgba32f" fills="kd dense"
strategy=binary-swap shared=--shared half="" netcluster=0 repeat=1 copies=""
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
        --single-copy) copies=$2; shift 2 ;;
        *) echo "bench_vs_icet.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
mkdir -p bench-out
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
# Across the namespace nodes: rank i on node i (every round and the gather over the links).
[ "$netcluster" -eq 1 ] && mpi=(scripts/netcluster.sh mpirun --oversubscribe --bind-to none --map-by node)
# Open MPI moves a large message between ranks of one node either by one copy straight from the
# sender's memory (CMA) or through shared-memory fragments (none). Which is faster depends on
# the kernel and on how many ranks share the cores, and it differs between kdswap and IceT
# (docs/PERFORMANCE.md, "Against IceT"). It is one setting of the whole process, so each
# mechanism is a run of its own, and each side is timed at its best.
[ -n "$copies" ] || { copies="cma none"; [ "$netcluster" -eq 1 ] && copies=cma; }
range="" rule=""
[ "$repeat" -gt 1 ] && range=" ratio range ($repeat runs) |" rule="---|"
echo "| P | size | format | fill | kdswap ms | IceT ms | kdswap/IceT |$range ideal ms | kdswap/ideal | kdswap bytes/rank | IceT bytes/rank | IceT strategy | single copy (kdswap, IceT) |"
echo "|---|---|---|---|---|---|---|$rule---|---|---|---|---|---|"
for fill in $fills; do
  for format in $formats; do
    for s in $sizes; do
      for p in $ranks; do
        jsons=()
        for run in $(seq "$repeat"); do
          for copy in $copies; do
            json="bench-out/icet_${fill}_${format}_${s}_p${p}_run${run}_${copy}.json"
            "${mpi[@]}" --mca btl_vader_single_copy_mechanism "$copy" -np "$p" "$kdswap" \
                bench composite --fill "$fill" --format "$format" --size "${s}x${s}" --frames 11 \
                --strategy "$strategy" "$shared" $half --vs-icet --check --json "$json" >/dev/null
            jsons+=("$run:$copy:$json")
          done
        done
        /usr/bin/python3 - "$p" "$s" "$format" "$fill" "${jsons[@]}" <<'PY'
import collections, json, statistics, sys
p, s, fmt, fill = sys.argv[1:5]
byRun = collections.defaultdict(list)  # run -> [(mechanism, result)]
for arg in sys.argv[5:]:
    run, copy, path = arg.split(":", 2)
    byRun[run].append((copy, json.load(open(path))))
# Per run, each side at its best mechanism.
def best(results, time):
    return min(results, key=lambda cj: time(cj[1]))
kd = [best(r, lambda j: j["median_ms"]) for r in byRun.values()]
ice = [best(r, lambda j: j["icet"]["median_ms"]) for r in byRun.values()]
med = statistics.median
ms = med(j["median_ms"] for _, j in kd)
icet = med(j["icet"]["median_ms"] for _, j in ice)
ideal = med(j["ideal_ms"] for _, j in kd)
ratios = sorted(a["median_ms"] / b["icet"]["median_ms"] for (_, a), (_, b) in zip(kd, ice))
last = kd[-1][1]
spread = f" {ratios[0]:.2f}–{ratios[-1]:.2f} |" if len(ratios) > 1 else ""
winner = lambda picks: collections.Counter(c for c, _ in picks).most_common(1)[0][0]
print(f"| {p} | {s}² | {fmt} | {fill} | {ms:.3f} | {icet:.3f} | {med(ratios):.2f} |{spread} "
      f"{ideal:.3f} | {ms / ideal:.2f} | {last['bytes_per_rank']:.0f} | "
      f"{ice[-1][1]['icet']['bytes_per_rank']:.0f} | {ice[-1][1]['icet']['strategy']} | "
      f"{winner(kd)}, {winner(ice)} |")
PY
      done
    done
  done
done
