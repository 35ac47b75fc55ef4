#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). Arguments go to ctest,
# e.g. scripts/test.sh -L unit. KDSWAP_SANITIZE=address,undefined builds with sanitizers.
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
