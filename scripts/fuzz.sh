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
    # It runs in fork mode, going on past the library's crashes (each input is judged below).
    fork=()
    [ "$t" = hdf5 ] && env=(ASAN_OPTIONS=allocator_may_return_null=1
        LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0) &&
        fork=(-fork=1 -ignore_crashes=1)
    (cd build-fuzz/findings && env "${env[@]}" "../tests/fuzz/fuzz_$t" -max_total_time="$seconds" \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${fork[@]}" "../../$work" \
        "../../tests/fuzz/corpus/$t") >"$log" 2>&1 || status=$?
    # The last status line: "#RUNS DONE cov: C ft: F corp: N/SIZE ...".
    last=$(grep -E "^#[0-9]+" "$log" | tail -1)
    runs=$(echo "$last" | sed -E 's/^#([0-9]+).*/\1/')
    cov=$(echo "$last" | sed -nE 's/.* cov: ([0-9]+).*/\1/p')
    ft=$(echo "$last" | sed -nE 's/.* ft: ([0-9]+).*/\1/p')
    corp=$(echo "$last" | sed -nE 's/.* corp: ([0-9]+).*/\1/p')
    found=none
    if [ "$t" = hdf5 ]; then
        # Each input kept, replayed alone: a memory error, OOM or timeout whose innermost frame
        # outside the sanitizers and libc is in libhdf5 is the library's (1.10.8 has known ones
        # on corrupt files, docs/RELIABILITY.md): reported and kept in findings/libhdf5, not
        # failed. One in kdswap's code fails like any other target's.
        ours=0 theirs=0
        mkdir -p build-fuzz/findings/libhdf5
        for input in build-fuzz/findings/crash-* build-fuzz/findings/oom-* \
                build-fuzz/findings/timeout-*; do
            [ -e "$input" ] || continue
            # (An allocation over 1 GiB reports its own stack: the target reads at most 16 MiB.)
            replay=$(env "${env[@]}" timeout 120 build-fuzz/tests/fuzz/fuzz_hdf5 -rss_limit_mb=2048 \
                -malloc_limit_mb=1024 -timeout=10 "$input" 2>&1) || true
            first=$(echo "$replay" | grep -E "^ +#[0-9]+ 0x" | grep -vE \
                "libFuzzer|compiler-rt|sanitizer|/asan/|/ubsan/|sysdeps|__interceptor_|libc\.so|libstdc|fuzz_hdf5\+0x" |
                head -1) || true
            if ! echo "$replay" | grep -qE "ERROR: |runtime error: "; then
                echo "fuzz.sh: $input: not reproduced alone (kept)" >&2
            elif echo "$first" | grep -q "libhdf5"; then
                theirs=$((theirs + 1))
                mv "$input" build-fuzz/findings/libhdf5/
            else
                ours=$((ours + 1))
                echo "fuzz.sh: $input: in kdswap's code: ${first:-no stack}" >&2
            fi
        done
        [ "$theirs" -gt 0 ] && found="$theirs in libhdf5, not kdswap (build-fuzz/findings/libhdf5)"
        if [ "$ours" -gt 0 ]; then
            found="$ours in kdswap: see $log"
            failed=1
        fi
    elif [ "$status" -ne 0 ] || ls build-fuzz/findings/crash-* build-fuzz/findings/timeout-* \
            build-fuzz/findings/oom-* >/dev/null 2>&1; then
        found="see $log"
        failed=1
    fi
    echo "| fuzz_$t | $seconds | $runs | $cov | $ft | $corp | $found |"
done
exit $failed
