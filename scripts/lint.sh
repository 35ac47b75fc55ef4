#!/usr/bin/env bash
# clang-tidy (Debian's clang-tidy 14) with the project's chosen checks (.clang-tidy: bugprone,
# performance, a few modernize) over every C++ source of src/, compositor/, session/, node/, host/ and
# tests/ (not the fuzz targets, which only build-fuzz/ compiles). Configures build/ with
# compile_commands.json first.
# Exit 1 when any check warns, with the warnings; 0 and a count when the tree is clean.
#   scripts/lint.sh [-j N] [FILE...]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
if [ "${1:-}" = -j ]; then
    jobs=${2:?-j needs a number}
    shift 2
fi
command -v clang-tidy >/dev/null || { echo "lint.sh: needs clang-tidy (apt-get install clang-tidy)" >&2; exit 2; }
[ -f build/CMakeCache.txt ] || scripts/setup.sh
cmake -S . -B build -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
# The embedded shaders and other generated headers must exist before the sources are read.
cmake --build build -j"$jobs" >/dev/null
if [ $# -gt 0 ]; then
    files=("$@")
else
    mapfile -t files < <(git ls-files 'src/*.cpp' 'compositor/*.cpp' 'session/*.cpp' 'node/*.cpp' 'host/*.cpp' \
        'tests/*.cpp' | grep -v '^tests/fuzz/')
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 4 clang-tidy -p build --quiet >"$log" 2>/dev/null || true
warnings=$(grep -c "warning:" "$log" || true)
if [ "$warnings" -gt 0 ]; then
    cat "$log"
    echo "lint.sh: $warnings warnings in ${#files[@]} files" >&2
    exit 1
fi
echo "lint.sh: ${#files[@]} files, no warnings"
