#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang and -fsanitize=fuzzer,address,undefined
# in build-fuzz/, then runs each over its seed corpus and fuzzes it for SECONDS (default 60).
# New inputs go to build-fuzz/tests/fuzz/corpus/<target>; a crash leaves crash-* files in
# build-fuzz/findings/ and fails the script. Copy a fixed crash into tests/fuzz/corpus/<target>
# as a regression input.
#   scripts/fuzz.sh [SECONDS] [--only "nifti nrrd ..."] [--seeds]   (--seeds: rewrite the seeds)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60 only="" seeds=0
while [ $# -gt 0 ]; do
    case "$1" in
        --only) only=$2; shift 2 ;;
        --seeds) seeds=1; shift ;;
        [0-9]*) seconds=$1; shift ;;
        *) echo "fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
command -v clang++ >/dev/null || { echo "fuzz.sh: needs clang (apt-get install clang)" >&2; exit 1; }
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DKDSWAP_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DKDSWAP_FUZZ_SECONDS="$seconds" >/dev/null
status=0
cmake --build build-fuzz -j"$(nproc)" --target fuzz_all fuzz_make_corpus >build-fuzz/build.log 2>&1 || status=$?
[ "$status" -eq 0 ] || { grep -E "error" build-fuzz/build.log | head -20 >&2; echo "fuzz.sh: the build failed" >&2; exit 1; }
if [ "$seeds" -eq 1 ]; then
    # The generated seeds are rewritten; the regression inputs of findings stay.
    find tests/fuzz/corpus -type f ! -name 'regression-*' -delete
    build-fuzz/tests/fuzz/fuzz_make_corpus . tests/fuzz/corpus
fi
targets=${only:-nifti nifti_gz nrrd vtk vti tiff raw scene transfer_function frame_message control}
mkdir -p build-fuzz/findings build-fuzz/logs
failed=0
echo "| target | seconds | runs | coverage (edges) | features | corpus | findings |"
echo "|---|---|---|---|---|---|---|"
for t in $targets; do
    work=build-fuzz/tests/fuzz/corpus/$t
    log=build-fuzz/logs/$t.log
    mkdir -p "$work"
    status=0
    (cd build-fuzz/findings && "../tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 "../../$work" "../../tests/fuzz/corpus/$t") \
        >"$log" 2>&1 || status=$?
    # The last status line: "#RUNS DONE cov: C ft: F corp: N/SIZE ...".
    last=$(grep -E "^#[0-9]+" "$log" | tail -1)
    runs=$(echo "$last" | sed -E 's/^#([0-9]+).*/\1/')
    cov=$(echo "$last" | sed -nE 's/.* cov: ([0-9]+).*/\1/p')
    ft=$(echo "$last" | sed -nE 's/.* ft: ([0-9]+).*/\1/p')
    corp=$(echo "$last" | sed -nE 's/.* corp: ([0-9]+).*/\1/p')
    found=none
    if [ "$status" -ne 0 ] || ls build-fuzz/findings/crash-* build-fuzz/findings/timeout-* \
            build-fuzz/findings/oom-* >/dev/null 2>&1; then
        found="see $log"
        failed=1
    fi
    echo "| fuzz_$t | $seconds | $runs | $cov | $ft | $corp | $found |"
done
exit $failed
