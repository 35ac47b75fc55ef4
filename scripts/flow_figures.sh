#!/usr/bin/env bash
# Renders the pictures of docs/flow.md (docs/images/flow/*.png) with a host and 4 render ranks:
# the feature-enhancement paper's two figures — vorticity magnitude with pencil strokes of the
# velocity (short, long, coloured by speed; scenes/flow-strokes.json) and a wake-vortex pair with
# sparse short and dense long strokes (scenes/wake-vortex.json) — and multivariate enhancement,
# the speed with and without its opacity weighted by the vorticity (scenes/flow-multivariate.json).
# The command of each picture is the line that makes it here.
#   scripts/flow_figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/kdswap ] || scripts/setup.sh
out=docs/images/flow
mkdir -p "$out"
export OMPI_MCA_rmaps_base_oversubscribe=1
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { mpirun -np 5 --bind-to none build/kdswap render --quiet "$@"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run --scene scenes/flow-strokes.json --out "$out/strokes-short.png"
run --scene scenes/flow-strokes.json --strokes density:700 --stroke-length 0.5 \
    --out "$out/strokes-long.png"
run --scene scenes/flow-strokes.json --stroke-color speed --stroke-style plain \
    --stroke-width 2.5 --out "$out/strokes-speed.png"
run --scene scenes/wake-vortex.json --out "$out/wake-sparse-short.png"
run --scene scenes/wake-vortex.json --strokes density:1500 --stroke-length 0.6 \
    --stroke-width 1.5 --stroke-opacity 0.6 --out "$out/wake-dense-long.png"
# The speed alone, with the multivariate scene's transfer function and camera.
/usr/bin/python3 - "$tmp/speed.json" <<'PY'
import json, sys
scene = json.load(open("scenes/flow-multivariate.json"))
first = scene["volumes"][0]
del first["weight_by"]
scene["volumes"] = [first]
del scene["fusion"]
first["path"] = "taylor-green:96"
json.dump(scene, open(sys.argv[1], "w"))
PY
run --scene "$tmp/speed.json" --out "$out/multivariate-speed.png"
run --scene scenes/flow-multivariate.json --out "$out/multivariate-weighted.png"
echo "flow_figures.sh: wrote $out/*.png"
