#!/usr/bin/env bash
# Installs every Debian 12 package kdswap needs (quietly, and only what is missing), then
# configures and builds into build/. Idempotent. Options:
#   --sanitize address,undefined   build with sanitizers (into build/ too)
#   --werror                       warnings as errors (CI)
#   --with-icet                    also install ParaView's IceT (paraview-dev, paraview) and
#                                  build the IceT comparison (-DKDSWAP_WITH_ICET=ON)
#   --packages-only                install the packages and stop (scripts/test.sh builds itself)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
    build-essential cmake pkg-config
    iproute2                            # scripts/netcluster.sh: network namespaces (ctest -L cluster)
    libopenmpi-dev openmpi-bin          # MPI
    libosmesa6-dev                      # OSMesa (Mesa llvmpipe, GL 4.5 compatibility)
    libglm-dev                          # vector maths
    libopenexr-dev                      # EXR output
    libpng-dev zlib1g-dev               # PNG output, gzip'd NIfTI/NRRD
    libturbojpeg0-dev                   # JPEG frames for the viewer (encoded in memory)
    libboost-dev                        # the viewer's HTTP/WebSocket server (Boost.Beast)
    chromium chromium-driver python3-selenium  # the viewer's browser tests (ctest -L web)
    libsdl2-dev                         # --window: the desktop window (SDL2's software renderer, no GL)
    xvfb xdotool x11-apps               # the window's test under Xvfb (ctest -L window)
    libnifti2-dev                       # NIfTI qform/sform placement (the reference library)
    libtiff-dev                         # TIFF stacks (confocal and light-sheet microscopy)
    libhdf5-openmpi-dev                 # HDF5 volumes (simulation output, microscopy)
    clang libclang-rt-14-dev            # the libFuzzer targets (tests/fuzz, scripts/fuzz.sh)
    liblz4-dev                          # lz4 compression in the compositing benchmark
    nlohmann-json3-dev libcli11-dev     # scene/TF JSON, command line
    libgtest-dev clang-format           # tests, the format check
    python3-numpy python3-matplotlib    # scripts/scaling.py (/usr/bin/python3)
    mricron-data                        # ch2 MRI and atlases (demo, golden tests)
)

cmake_flags=(-DCMAKE_BUILD_TYPE=Release -DKDSWAP_SANITIZE= -DKDSWAP_WERROR=OFF -DKDSWAP_WITH_ICET=OFF
             -DKDSWAP_TESTS=all)
packages_only=0
while [ $# -gt 0 ]; do
    case "$1" in
        --sanitize) cmake_flags+=("-DKDSWAP_SANITIZE=$2" -DCMAKE_BUILD_TYPE=RelWithDebInfo); shift 2 ;;
        --werror) cmake_flags+=(-DKDSWAP_WERROR=ON); shift ;;
        --with-icet) cmake_flags+=(-DKDSWAP_WITH_ICET=ON); packages+=(paraview-dev paraview); shift ;;
        --packages-only) packages_only=1; shift ;;
        *) echo "setup.sh: unknown option '$1'; expected --sanitize LIST, --werror, --with-icet," \
                "or --packages-only" >&2; exit 2 ;;
    esac
done

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup.sh: installing ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
[ "$packages_only" = 1 ] && exit 0

cmake -S . -B build "${cmake_flags[@]}" >/dev/null
# The build's own status decides (a failed compile must not leave old binaries to test); the
# log is shown without its progress lines.
status=0
cmake --build build -j"$(nproc)" >build/build.log 2>&1 || status=$?
grep -Ev '^\[ *[0-9]+%\]|^-- |Consolidate compiler|Built target' build/build.log || true
[ "$status" -eq 0 ] || { echo "setup.sh: the build failed (exit $status)" >&2; exit 1; }
