#!/usr/bin/env bash
# Installs what is missing, builds, and runs the tests (docs/RELIABILITY.md#what-runs-where).
#
# scripts/test.sh               the whole suite, as CI runs it, in two builds: build/ (Release,
#                               the tests of KDSWAP_TESTS=release) and build-sanitize/ (ASan and
#                               UBSan, the tests of KDSWAP_TESTS=sanitize). Each phase prints
#                               when it starts and how long it took.
# scripts/test.sh CTEST-ARGS    builds build/ with every test and runs ctest there with the
#                               arguments, e.g. scripts/test.sh -L unit, -R host_golden.
# scripts/test.sh --sanitize [CTEST-ARGS]
#                               builds build-sanitize/ and runs its half (or, with arguments,
#                               any test of the suite selected by them) under the sanitizers.
#
# Environment: KDSWAP_WITH_ICET=1 also installs ParaView's IceT and runs its tests (CI sets it);
# KDSWAP_WERROR=1 (or CI set) builds with -Werror; KDSWAP_REQUIRE_ALL=1 (CI) makes a test that
# cannot run for want of a tool a failure, not a skip; KDSWAP_TEST_JOBS (default 2) is how
# many tests ctest runs side by side (tests that need the whole machine run alone: RUN_SERIAL).
#
# Under the sanitizers any finding fails its test: undefined behaviour stops the process, an
# ASan error or a leak ends it with exit code 23 (never kdswap's own 1, so that a bad-input
# case whose error path leaks fails its "every rank exits 1" check), and so does an MPI or
# OSMesa handle left at the end (tests/sanitizers/handle_count.cpp). The environment each kind
# of test needs is set by tests/CMakeLists.txt, so that ctest alone runs them the same way.
set -euo pipefail
cd "$(dirname "$0")/.."
# MPI tests oversubscribe this machine's cores; as root, mpirun needs leave.
export OMPI_MCA_rmaps_base_oversubscribe=1
if [ "$(id -u)" -eq 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
jobs=${KDSWAP_TEST_JOBS:-2}

# Phases: a start line and a duration line each, so that a regression shows in CI's log.
suite_start=$SECONDS
phase_name="" phase_start=0
phase() {
    phase_end
    phase_name=$1 phase_start=$SECONDS
    echo "== test.sh: $phase_name: started at $(date +%T) ($((SECONDS - suite_start)) s in)"
}
phase_end() {
    [ -n "$phase_name" ] && echo "== test.sh: $phase_name: took $((SECONDS - phase_start)) s"
    phase_name=""
}

setup_flags=()
[ "${KDSWAP_WITH_ICET:-0}" = 1 ] && setup_flags+=(--with-icet)
werror=OFF
if [ "${KDSWAP_WERROR:-0}" = 1 ] || [ -n "${CI:-}" ]; then
    werror=ON
    setup_flags+=(--werror)
fi

# build DIR LOG CMAKE-ARGS...: configures and builds; the build's own status decides.
build() {
    local dir=$1
    shift
    mkdir -p "$dir"
    cmake -S . -B "$dir" "$@" >"$dir/configure.log" 2>&1 || {
        cat "$dir/configure.log" >&2
        echo "test.sh: configuring $dir failed" >&2
        exit 1
    }
    local status=0
    cmake --build "$dir" -j"$(nproc)" >"$dir/build.log" 2>&1 || status=$?
    if [ "$status" -ne 0 ]; then
        grep -E "error|Error" "$dir/build.log" | head -20 >&2
        echo "test.sh: the build of $dir failed ($dir/build.log)" >&2
        exit 1
    fi
}

sanitize_build() {
    build build-sanitize -DKDSWAP_SANITIZE=address,undefined -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DKDSWAP_WITH_ICET=OFF -DKDSWAP_WERROR=$werror "-DKDSWAP_TESTS=$1"
}

# The suppressions of Open MPI's leaks (tests/sanitizers/lsan.supp) hold only while kdswap's
# own code calls no asprintf, which its vasprintf entry would hide: checked here.
check_no_asprintf() {
    if grep -rnE '\bv?asprintf\b' src compositor node host >&2; then
        echo "test.sh: kdswap code calls asprintf, which lsan.supp suppresses as Open MPI's" >&2
        exit 1
    fi
}

run_ctest() {
    local dir=$1
    shift
    # No tests selected (a label typo) is a failure, not a pass.
    ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" "$@"
}

if [ "${1:-}" = --sanitize ]; then
    shift
    phase "packages"
    scripts/setup.sh --packages-only "${setup_flags[@]}"
    check_no_asprintf
    phase "build-sanitize"
    if [ $# -gt 0 ]; then sanitize_build all; else sanitize_build sanitize; fi
    phase "tests (sanitize)"
    run_ctest build-sanitize "$@"
    phase_end
    exit 0
fi

if [ $# -gt 0 ]; then
    scripts/setup.sh "${setup_flags[@]}"
    run_ctest build "$@"
    exit 0
fi

# The whole suite.
phase "packages"
scripts/setup.sh --packages-only "${setup_flags[@]}"
check_no_asprintf
phase "build (release)"
icet=OFF
[ "${KDSWAP_WITH_ICET:-0}" = 1 ] && icet=ON
build build -DCMAKE_BUILD_TYPE=Release -DKDSWAP_SANITIZE= -DKDSWAP_WERROR=$werror \
    -DKDSWAP_WITH_ICET=$icet -DKDSWAP_TESTS=release
# The release half's tests wait much of their time on browsers, windows, sockets and the
# namespace cluster's links: the sanitizer build compiles beside them, at a lower priority so
# that the tests keep the cores they ask for.
phase "tests (release), the sanitizer build beside them"
mkdir -p build-sanitize
(
    start=$SECONDS
    renice -n 10 "$BASHPID" >/dev/null  # the compiler processes inherit it
    sanitize_build sanitize
    echo "== test.sh: build-sanitize (beside the release tests): took $((SECONDS - start)) s"
) >build-sanitize/beside.log 2>&1 &
builder=$!
status=0
run_ctest build || status=$?
echo "== test.sh: the release tests ended $((SECONDS - phase_start)) s into the phase"
build_status=0
wait "$builder" || build_status=$?
cat build-sanitize/beside.log
[ "$build_status" -eq 0 ] || { echo "test.sh: the sanitizer build failed" >&2; exit 1; }
phase "tests (sanitize)"
run_ctest build-sanitize || status=$?
phase_end
echo "== test.sh: the whole suite took $((SECONDS - suite_start)) s"
[ "$status" -eq 0 ] || { echo "test.sh: tests failed (above)" >&2; exit 1; }
