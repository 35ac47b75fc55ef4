#!/usr/bin/env bash
# Renders the pictures of docs/styles.md (docs/images/styles/*.png, 256²): every style on the
# demo scene (scenes/ch2.json) or the illustrative one, with a host and 4 render ranks. The
# command of each picture is the line that makes it here.
#   scripts/style_gallery.sh [--size 256]
set -euo pipefail
cd "$(dirname "$0")/.."
size=256
[ "${1:-}" = "--size" ] && size=$2
[ -x build/kdswap ] || scripts/setup.sh
out=docs/images/styles
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Transfer functions for the projections (ch2's values run 0-254): grey ramps for MIP and the
# average (whose values are lower), opaque from value 20 for MinIP (inside a clip box within the
# head: every ray through the volume's box also crosses air, whose minimum would win).
cat >"$tmp/grey.json" <<'JSON'
{"Name": "grey ramp over ch2", "RGBPoints": [0, 0, 0, 0, 254, 1, 1, 1],
 "Points": [0, 0, 0.5, 0, 254, 1, 0.5, 0]}
JSON
cat >"$tmp/average.json" <<'JSON'
{"Name": "grey ramp over the head's average values", "RGBPoints": [0, 0, 0, 0, 70, 1, 1, 1],
 "Points": [0, 0, 0.5, 0, 70, 1, 0.5, 0]}
JSON
cat >"$tmp/minip.json" <<'JSON'
{"Name": "cool to warm, opaque from value 20 (inside the head)", "ColorSpace": "Diverging",
 "RGBPoints": [20, 0.23, 0.30, 0.75, 120, 0.87, 0.87, 0.87, 254, 0.71, 0.02, 0.15],
 "Points": [0, 0, 0.5, 0, 19, 0, 0.5, 0, 20, 1, 0.5, 0, 254, 1, 0.5, 0]}
JSON
mpi=(mpirun --oversubscribe --bind-to none -np 5)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
demo=(build/kdswap render --scene scenes/ch2.json --size "${size}x${size}" --quiet)
render() {  # name, then the flags that make the picture
    local name=$1
    shift
    "${mpi[@]}" "${demo[@]}" --out "$out/$name.png" "$@" >/dev/null
    echo "style_gallery.sh: $out/$name.png: $*"
}
render post --shading none --classification post
render pre --shading none
render phong
render gooch --shading gooch
render silhouettes --silhouettes
render gradient-opacity --gradient-opacity ramp
render depth-cue --depth-cue
render isosurfaces --iso 45:0.93,0.68,0.52,0.5 --iso 105:1,1,1,1 \
    --clip-plane 0,-17,19,0.66,-0.71,-0.26 --no-capping
render clip-plane --clip-plane 0,-17,19,0.66,-0.71,-0.26
render clip-box --clip-box -90,-60,-71,90,126,40
render mip --shading none --projection mip --tf "$tmp/grey.json"
render minip --shading none --projection minip --tf "$tmp/minip.json" \
    --clip-box -55,-90,-35,55,60,65
render average --shading none --projection average --tf "$tmp/average.json"
render slice --method slice
"${mpi[@]}" build/kdswap render --scene scenes/ch2-illustrative.json --size "${size}x${size}" \
    --quiet --out "$out/illustrative.png" >/dev/null
echo "style_gallery.sh: $out/illustrative.png: --scene scenes/ch2-illustrative.json"
