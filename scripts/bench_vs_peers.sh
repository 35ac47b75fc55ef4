#!/usr/bin/env bash
# kdswap against its peers on ch2 at 512², each comparison with kdswap and the peer alternating
# in one run (the order flips every repeat) so both see the same machine. kdswap: a host and
# --ranks render ranks (mpirun --bind-to none), ray casting, post-classification (VTK and
# ParaView post-classify too), the occlusion pass on (its default), bricks native and 256;
# its time is the host's whole frame (total_s of --stats: broadcast, render, composite, PNG).
# The peers' time is Render + WaitForCompletion alone (no image written).
#   (a)      vs plain VTK 9.2's vtkGPUVolumeRayCastMapper (scripts/vtk_volbench.py, a copy of
#            shared/bench/vtk_volbench.py) at its step, 1 voxel (SetSampleDistance(1),
#            SetAutoAdjustSampleDistances(0)), on ParaView's camera path: scenes/ch2-peer.json
#            is vtk_volbench's scene in kdswap's coordinates (the camera shifted by ch2's NIfTI
#            origin (-90,-125,-71), since kdswap places the volume there and VTK at 0).
#   (b-peer) vs ParaView 5.11's pvbatch (scripts/pvbatch_ch2.py) at its step, half a voxel
#            (the Smart mapper's, not settable), on that path;
#   (b-demo) the same on the demo scene (scenes/ch2.json, the MRI preset);
#   (c)      lighting on: kdswap --shading phong against VTK with ShadeOn(), both with kdswap's
#            Blinn-Phong terms (ambient 0.25, diffuse 0.75, specular 0.3, power 24) at step 1;
#            the light models differ (see scripts/vtk_volbench.py).
# Every side renders the same cameras: the scene's, then 10° of azimuth a frame about the view
# up as given (vtkCamera::Azimuth; kdswap --frames F+1 --orbit 10·(F+1)); the first frame
# (uploads, shader builds) is left out of every median, which is over the F frames after it.
# Prints one markdown row per comparison: medians over the repeats of each run's median.
# Writes under bench-out/vs-peers/: each side's first frame (CMP-kdswap-RES.png, CMP-PEER.png),
# side by side with 4x their difference (CMP-RES-vs-PEER.png), images.txt (what differs),
# commands.txt (every command line), runs.tsv (every run's median), logs/.
# Needs `apt-get install paraview python3-paraview xvfb` (not part of setup.sh).
#   scripts/bench_vs_peers.sh [--repeats 3] [--frames 10] [--ranks 4] [--size 512]
#                             [--brick-res "native 256"] [--pv-ranks "1"]
#                             [--only "a b-peer b-demo c"]
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=3 frames=10 ranks=4 size=512 bricks="native 256" pv_ranks=1 only="a b-peer b-demo c"
while [ $# -gt 0 ]; do
    case "$1" in
        --repeats) repeats=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --ranks) ranks=$2; shift 2 ;;
        --size) size=$2; shift 2 ;;
        --brick-res) bricks=$2; shift 2 ;;
        --pv-ranks) pv_ranks=$2; shift 2 ;;
        --only) only=$2; shift 2 ;;
        *) echo "bench_vs_peers.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
for tool in pvbatch xvfb-run; do
    command -v "$tool" >/dev/null || {
        echo "bench_vs_peers.sh: needs $tool (apt-get install paraview python3-paraview xvfb)" >&2
        exit 1
    }
done
/usr/bin/python3 -c "import vtkmodules, PIL, numpy" 2>/dev/null || {
    echo "bench_vs_peers.sh: needs VTK, PIL and numpy for /usr/bin/python3" \
        "(apt-get install python3-paraview python3-pil)" >&2
    exit 1
}
[ -x build/kdswap ] || scripts/setup.sh

out=bench-out/vs-peers
mkdir -p "$out/logs" "$out/frames"
rm -f "$out"/*.png "$out"/logs/* "$out"/frames/*  # no image of an earlier run passes for this one
: >"$out/runs.tsv"
: >"$out/commands.txt"
: >"$out/images.txt"
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
xvfb=(xvfb-run -a -s "-screen 0 1024x1024x24 -noreset -ac")
lighting=0.25,0.75,0.3,24  # kdswap's Blinn-Phong defaults, given to both sides explicitly
kd_frames=$((frames + 1)) orbit=$((10 * (frames + 1)))

# What each comparison renders: kdswap's scene, step and style; its peers.
declare -A scene step style peers
scene[a]=scenes/ch2-peer.json step[a]=1 style[a]="" peers[a]=vtk
scene[b-peer]=scenes/ch2-peer.json step[b-peer]=0.5 style[b-peer]=""
scene[b-demo]=scenes/ch2.json step[b-demo]=0.5 style[b-demo]="--shading none"  # the demo scene shades; pvbatch does not
peers[b-peer]="" peers[b-demo]=""
for np in $pv_ranks; do peers[b-peer]+=" pv$np" peers[b-demo]+=" pv$np"; done
scene[c]=scenes/ch2-peer.json step[c]=1 style[c]="--shading phong --lighting $lighting"
peers[c]=vtk-phong
for cmp in $only; do
    [ -n "${scene[$cmp]:-}" ] || { echo "bench_vs_peers.sh: --only: unknown '$cmp'" >&2; exit 2; }
done

# record REPEAT COMPARISON SIDE MEDIAN
record() { printf '%s\t%s\t%s\t%s\n' "$@" >>"$out/runs.tsv"; }

run_kdswap() {  # REPEAT COMPARISON BRICK_RES
    local r=$1 cmp=$2 res=$3 stats="$out/logs/r$1-$2-kdswap-$3.json"
    # shellcheck disable=SC2206
    local cmd=("${mpi[@]}" -np $((ranks + 1)) build/kdswap render --scene "${scene[$cmp]}"
        --sample-distance "${step[$cmp]}" --method raycast --classification post
        --brick-res "$res" ${style[$cmp]} --size "${size}x${size}" --frames "$kd_frames"
        --orbit "$orbit" --quiet --stats "$stats" --out "$out/frames/kdswap.png")
    [ "$r" -eq 1 ] && echo "($cmp) kdswap $res: $(printf '%q ' "${cmd[@]}")" >>"$out/commands.txt"
    if "${cmd[@]}" >"$out/logs/r$r-$cmp-kdswap-$res.log" 2>&1; then
        record "$r" "$cmp" "kdswap-$res" "$(/usr/bin/python3 -c '
import json, statistics, sys
frames = json.load(open(sys.argv[1]))["frames"][1:]
print(statistics.median(f["total_s"] for f in frames))' "$stats")"
        [ "$r" -eq 1 ] && cp "$out/frames/kdswap_0000.png" "$out/$cmp-kdswap-$res.png"
    else
        echo "bench_vs_peers.sh: ($cmp) kdswap $res failed, see $out/logs/r$r-$cmp-kdswap-$res.log" >&2
        record "$r" "$cmp" "kdswap-$res" nan
    fi
    return 0
}

run_peer() {  # REPEAT COMPARISON PEER
    local r=$1 cmp=$2 peer=$3 json="$out/logs/r$1-$2-$3.json" first="$out/$2-$3.png" cmd
    # The first repeat's first frame is kept for the side-by-side check, later ones in logs/.
    [ "$r" -eq 1 ] || first="$out/logs/r$r-$cmp-$peer-first.png"
    case "$peer" in
        vtk | vtk-phong)
            cmd=("${xvfb[@]}" /usr/bin/python3 scripts/vtk_volbench.py --sample-distance "${step[$cmp]}"
                --size "$size" --frames "$frames" --out "$out/logs" --tag "r$r-$cmp-$peer"
                --first-png "$first")
            [ "$peer" = vtk-phong ] && cmd+=(--shade --lighting "$lighting") ;;
        pv*)
            # mpirun forwards only its own variables: the X display must be named for every rank.
            cmd=("${xvfb[@]}" "${mpi[@]}" -x DISPLAY -x XAUTHORITY -np "${peer#pv}" pvbatch
                scripts/pvbatch_ch2.py --scene "${scene[$cmp]}" --size "$size"
                --frames "$kd_frames" --azimuth 10 --out "$out/logs/r$r-$cmp-$peer-last.png"
                --first-png "$first" --json "$json") ;;
    esac
    [ "$r" -eq 1 ] && echo "($cmp) $peer: $(printf '%q ' "${cmd[@]}")" >>"$out/commands.txt"
    if "${cmd[@]}" >"$out/logs/r$r-$cmp-$peer.log" 2>&1; then
        record "$r" "$cmp" "$peer" "$(/usr/bin/python3 -c '
import json, sys
print(json.load(open(sys.argv[1]))["median_frame_s"])' "$json")"
    else
        echo "bench_vs_peers.sh: ($cmp) $peer failed, see $out/logs/r$r-$cmp-$peer.log" >&2
        record "$r" "$cmp" "$peer" nan
    fi
    return 0
}

for r in $(seq "$repeats"); do
    for cmp in $only; do
        if [ $((r % 2)) -eq 1 ]; then
            for res in $bricks; do run_kdswap "$r" "$cmp" "$res"; done
            for peer in ${peers[$cmp]}; do run_peer "$r" "$cmp" "$peer"; done
        else
            for peer in ${peers[$cmp]}; do run_peer "$r" "$cmp" "$peer"; done
            for res in $bricks; do run_kdswap "$r" "$cmp" "$res"; done
        fi
    done
done

# Side by side: kdswap's first frame against each peer's, for every brick resolution.
for cmp in $only; do
    for peer in ${peers[$cmp]}; do
        for res in $bricks; do
            a="$out/$cmp-kdswap-$res.png" b="$out/$cmp-$peer.png"
            { [ -f "$a" ] && [ -f "$b" ]; } || continue
            /usr/bin/python3 scripts/compare_images.py "$a" "$b" --out "$out/$cmp-$res-vs-$peer.png" \
                --label "($cmp) kdswap $res vs $peer:" >>"$out/images.txt"
        done
    done
done

/usr/bin/python3 - "$out/runs.tsv" "$bricks" "$ranks" "$size" "$frames" "$lighting" "$only" <<'PY'
import collections, math, statistics, sys
path, bricks, ranks, size, frames, lighting, only = sys.argv[1:]
bricks, only, frames = bricks.split(), only.split(), int(frames)
runs = collections.defaultdict(list)  # (comparison, side) -> per-repeat medians
for line in open(path):
    r, cmp, side, value = line.split("\t")
    runs[cmp, side].append(float(value))

def med(values):
    values = [v for v in values if not math.isnan(v)]
    return statistics.median(values) if values else math.nan

cams = {"a": "ParaView's path", "b-peer": "ParaView's path", "b-demo": "demo scene",
        "c": "ParaView's path"}
steps = {"a": "1", "b-peer": "0.5", "b-demo": "0.5", "c": "1"}
scenes = {"a": "ch2-peer.json", "b-peer": "ch2-peer.json", "b-demo": "ch2.json",
          "c": "ch2-peer.json"}
kd_common = (f"{ranks} render ranks + host, --bind-to none, raycast, post, occlusion pass on, "
             f"{size}², whole frame with PNG")
def peer_text(cmp, peer):
    if peer.startswith("vtk"):
        shade = (f"ShadeOn, ambient/diffuse/specular/power {lighting}" if peer == "vtk-phong"
                 else "ShadeOff")
        return (f"VTK 9.2 vtkGPUVolumeRayCastMapper, SetSampleDistance({steps[cmp]}), "
                f"AutoAdjustSampleDistances 0, {shade}, Render+WaitForCompletion")
    return (f"pvbatch 5.11 -np {peer[2:]}, Smart mapper (GPU ray caster, step 0.5), "
            f"ShadeOff, camera reset off, Render+WaitForCompletion")
heads = [f"kdswap {b} s" for b in bricks] + ["peer s"] + [f"{b}/peer" for b in bricks]
print(f"frames: the first camera, then {frames} timed frames 10° apart; medians over "
      f"{max(len(v) for v in runs.values())} repeat(s) of each run's median")
print("| comparison | " + " | ".join(heads) + " | kdswap settings | peer settings |")
print("|---" * (len(heads) + 3) + "|")
for cmp in only:
    for peer in sorted({side for c, side in runs if c == cmp and not side.startswith("kdswap")}):
        p = med(runs[cmp, peer])
        k = [med(runs[cmp, f"kdswap-{b}"]) for b in bricks]
        style = "phong " + lighting if cmp == "c" else "no shading"
        kd = f"{scenes[cmp]}, step {steps[cmp]}, {style}, {kd_common}"
        cells = [f"{v:.3f}" for v in k] + [f"{p:.3f}"] + [f"{v / p:.2f}" for v in k]
        print(f"| ({cmp}) {cams[cmp]} vs {peer} | " + " | ".join(cells) +
              f" | {kd} | {peer_text(cmp, peer)} |")
PY
echo
cat "$out/images.txt"
echo "bench_vs_peers.sh: images, commands.txt and runs.tsv under $out/"
