#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). Arguments go to ctest,
# e.g. scripts/test.sh -L unit. KDSWAP_SANITIZE=address,undefined builds build/ with sanitizers;
# KDSWAP_WITH_ICET=1 builds with IceT (paraview-dev) and runs its tests too.
# Without arguments (the whole suite, as CI runs it) it also builds the libFuzzer targets with
# clang in build-fuzz/ and runs them (ctest label fuzz: each target over its seed corpus, then
# 5 s of fuzzing; scripts/fuzz.sh runs them longer).
#
# scripts/test.sh --sanitize [CTEST ARGS]: builds build-sanitize/ with AddressSanitizer and
# UndefinedBehaviorSanitizer and runs the unit, mpi (the compositor's), golden and badinput
# labels there (or the given ctest arguments). Any finding fails the run: undefined behaviour
# stops the process, an ASan error aborts it, and a leak makes it exit non-zero, which every
# test counts, the kdswap processes that the host tests launch included. Leaks of Open MPI's own
# allocations are suppressed in tests/sanitizers/lsan.supp, each with its reason
# (docs/RELIABILITY.md#sanitizers).
set -euo pipefail
cd "$(dirname "$0")/.."
# MPI tests oversubscribe this machine's cores; as root, mpirun needs leave.
export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "$(id -u)" -eq 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
if [ "${1:-}" = --sanitize ]; then
    shift
    scripts/setup.sh
    cmake -S . -B build-sanitize -DKDSWAP_SANITIZE=address,undefined \
        -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKDSWAP_WITH_ICET=OFF >/dev/null
    status=0
    cmake --build build-sanitize -j"$(nproc)" >build-sanitize/build.log 2>&1 || status=$?
    if [ "$status" -ne 0 ]; then
        grep -E "error" build-sanitize/build.log | head -20 >&2
        echo "test.sh: the sanitizer build failed (build-sanitize/build.log)" >&2
        exit 1
    fi
    # A finding exits 23, never 1 (kdswap's own failure code), so that a bad-input case whose
    # error path leaks or corrupts memory fails its "every rank exits 1" check.
    export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0
    export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=23
    asan=exitcode=23:detect_leaks=1
    run() { ctest --test-dir build-sanitize --output-on-failure --no-tests=error "$@"; }
    # The host tests, which launch kdswap under MPI, check leaks with the fast unwinder (the slow
    # one is ~60x slower through llvmpipe's JIT): every process keeps the libraries it loads to
    # the end (keep_loaded.cpp), so that the stacks of Open MPI's leaks name its components,
    # which lsan.supp suppresses. GCC 12's LeakSanitizer misreads a dynamic TLS block of those
    # processes and crashes at exit unless it leaves __tls_get_addr alone
    # (intercept_tls_get_addr=0: such blocks are then found as heap reachable from each thread's
    # TLS, as any allocation is). lsan.supp's vasprintf entry holds only while kdswap's own code
    # calls no asprintf: checked here.
    if grep -rnE '\bv?asprintf\b' src compositor node host >&2; then
        echo "test.sh: kdswap code calls asprintf, which lsan.supp suppresses as Open MPI's" >&2
        exit 1
    fi
    run_kept() {
        LD_PRELOAD=$PWD/build-sanitize/tests/libkdswap_keep_loaded.so \
            ASAN_OPTIONS=$asan:verify_asan_link_order=0:intercept_tls_get_addr=0 run "$@"
    }
    if [ $# -gt 0 ]; then
        run_kept "$@"
        exit 0
    fi
    # The tests without MPI as they are; the compositor's MPI tests with the slow unwinder,
    # whose stacks reach the Open MPI libraries that lsan.supp names (1 to 5 ranks: every fold
    # and 1 to 2 swap rounds; 7 to 9 add 7 minutes under the sanitizers for no new path, and CI
    # has 90 minutes for everything); the host tests (unit, golden, badinput) as above.
    ASAN_OPTIONS=$asan run -R '^(src|node)_unit$'
    ASAN_OPTIONS=$asan:fast_unwind_on_malloc=0 run -R '^compositor_mpi_np[1-5]$'
    run_kept -R '^host_(unit|golden|badinput)$'
    exit 0
fi
setup_flags=()
[ -n "${KDSWAP_SANITIZE:-}" ] && setup_flags+=(--sanitize "$KDSWAP_SANITIZE")
[ -n "${CI:-}" ] && setup_flags+=(--werror)
# KDSWAP_WITH_ICET=1 (CI sets it): also install ParaView's IceT and build its comparison and
# tests (icet_mpi: IceT against the serial reference at 1 to 9 ranks).
[ "${KDSWAP_WITH_ICET:-0}" = 1 ] && setup_flags+=(--with-icet)
scripts/setup.sh "${setup_flags[@]}"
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
