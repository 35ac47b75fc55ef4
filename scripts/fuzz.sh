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
targets=${only:-nifti nifti_gz nrrd vtk vti tiff hdf5 raw scene transfer_function frame_message control}
mkdir -p build-fuzz/findings build-fuzz/logs
failed=0
echo "| target | seconds | runs | coverage (edges) | features | corpus | findings |"
echo "|---|---|---|---|---|---|---|"
for t in $targets; do
    work=build-fuzz/tests/fuzz/corpus/$t
    log=build-fuzz/logs/$t.log
    mkdir -p "$work"
    status=0
    env=()
    # HDF5: the library's allocations as glibc answers them, its known leak suppressed
    # (tests/sanitizers/lsan.supp); see the findings check below.
    [ "$t" = hdf5 ] && env=(ASAN_OPTIONS=allocator_may_return_null=1
        LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0)
    (cd build-fuzz/findings && env "${env[@]}" "../tests/fuzz/fuzz_$t" -max_total_time="$seconds" \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "../../$work" \
        "../../tests/fuzz/corpus/$t") >"$log" 2>&1 || status=$?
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
        library=0
        # A memory error whose innermost frame outside the sanitizer runtime is in libhdf5 is
        # the library's (1.10.8 has known ones on corrupt files, docs/RELIABILITY.md): reported,
        # not failed. One in kdswap's code fails like any other target's.
        first=$(grep -E "^ +#[0-9]+ 0x" "$log" | grep -vE "fuzz_$t\+0x|libFuzzer|compiler-rt" | head -1)
        if [ "$t" = hdf5 ] && echo "$first" | grep -q "libhdf5"; then
            found="in libhdf5, not kdswap: see $log"
            library=1
            mkdir -p build-fuzz/findings/libhdf5
            mv build-fuzz/findings/crash-* build-fuzz/findings/oom-* build-fuzz/findings/leak-* \
                build-fuzz/findings/libhdf5/ 2>/dev/null || true
        fi
        [ "$library" -eq 1 ] || failed=1
    fi
    echo "| fuzz_$t | $seconds | $runs | $cov | $ft | $corp | $found |"
done
exit $failed
