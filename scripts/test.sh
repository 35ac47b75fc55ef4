#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). Arguments go to ctest,
# e.g. scripts/test.sh -L unit. KDSWAP_SANITIZE=address,undefined builds with sanitizers.
# Without arguments (the whole suite, as CI runs it) it also builds the libFuzzer targets with
# clang in build-fuzz/ and runs them (ctest label fuzz: each target over its seed corpus, then
# 5 s of fuzzing; scripts/fuzz.sh runs them longer).
set -euo pipefail
cd "$(dirname "$0")/.."
setup_flags=()
[ -n "${KDSWAP_SANITIZE:-}" ] && setup_flags+=(--sanitize "$KDSWAP_SANITIZE")
[ -n "${CI:-}" ] && setup_flags+=(--werror)
scripts/setup.sh "${setup_flags[@]}"
export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "$(id -u)" -eq 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
cd build
# No tests selected (a label typo, BUILD_TESTING=OFF) is a failure, not a pass.
ctest --output-on-failure --no-tests=error "$@"
if [ $# -eq 0 ]; then
    cd ..
    CC=clang CXX=clang++ cmake -S . -B build-fuzz -DKDSWAP_FUZZ=ON \
        -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKDSWAP_FUZZ_SECONDS=5 >/dev/null
    status=0
    cmake --build build-fuzz -j"$(nproc)" --target fuzz_all >build-fuzz/build.log 2>&1 || status=$?
    if [ "$status" -ne 0 ]; then
        grep -E "error" build-fuzz/build.log | head -20 >&2
        echo "test.sh: the fuzz build failed (build-fuzz/build.log)" >&2
        exit 1
    fi
    ctest --test-dir build-fuzz --output-on-failure --no-tests=error -L fuzz
fi
