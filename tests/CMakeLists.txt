# One GoogleTest binary per module, labelled for ctest (-L unit|mpi|golden|badinput|...).
#
# KDSWAP_TESTS chooses which tests this build registers (docs/RELIABILITY.md#what-runs-where):
#   all       every test (the default: `ctest` in a build of scripts/setup.sh runs everything);
#   release   the CI split's optimised half: what needs -O3 or what the sanitizers compile out
#             (the AVX2 blend kernels at 7-9 ranks, the memory bounds of the stored formats, a
#             golden render of each method), IceT, and what drives a browser, a window, a
#             cluster of namespaces or a soak;
#   sanitize  the other half, under ASan and UBSan: the unit tests, the compositor at 1-5
#             ranks, every golden, bad-input, fault and control test, the WebSocket protocol,
#             and the fuzz targets' corpora replayed.
# scripts/test.sh (no arguments: the whole suite, as CI runs it) builds build/ with `release`
# and build-sanitize/ with `sanitize`, so each assertion runs in one build, or in both where
# each build checks something the other cannot.
find_package(GTest REQUIRED)

set(KDSWAP_TESTS "all" CACHE STRING "Tests to register: all, release or sanitize")
set_property(CACHE KDSWAP_TESTS PROPERTY STRINGS all release sanitize)
if(NOT KDSWAP_TESTS MATCHES "^(all|release|sanitize)$")
    message(FATAL_ERROR "KDSWAP_TESTS=${KDSWAP_TESTS}: expected all, release or sanitize")
endif()
# KDSWAP_REQUIRE_ALL (.ci/run sets it): a test that cannot run for want of a tool is a failure,
# at configure time (clang-format, python3) and at run time (exit 77 counts as failed, a
# GTEST_SKIP fails its binary: tests/require_all.h).
if(DEFINED ENV{KDSWAP_REQUIRE_ALL} AND "$ENV{KDSWAP_REQUIRE_ALL}" STREQUAL "1")
    set(KDSWAP_REQUIRE_ALL ON)
else()
    set(KDSWAP_REQUIRE_ALL OFF)
endif()
set(KDSWAP_SKIP_CODE 77)
if(KDSWAP_REQUIRE_ALL)
    set(KDSWAP_SKIP_CODE "")  # no code means skipped
endif()

# Whether this build registers tests of `set` (release or sanitize).
macro(kdswap_registers set result)
    if(KDSWAP_TESTS STREQUAL "all" OR KDSWAP_TESTS STREQUAL "${set}")
        set(${result} ON)
    else()
        set(${result} OFF)
    endif()
endmacro()
kdswap_registers(release KDSWAP_RELEASE_TESTS)
kdswap_registers(sanitize KDSWAP_SANITIZE_TESTS)

set(KDSWAP_MPIEXEC_FLAGS --oversubscribe)
execute_process(COMMAND id -u OUTPUT_VARIABLE KDSWAP_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(KDSWAP_UID STREQUAL "0")
    list(APPEND KDSWAP_MPIEXEC_FLAGS --allow-run-as-root)
endif()
string(JOIN " " KDSWAP_MPIEXEC_FLAG_STRING ${KDSWAP_MPIEXEC_FLAGS})
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# Test binaries of one folder: tests/<folder>/*.cpp, plus the MPI-aware main where needed.
function(kdswap_test_binary name folder library main)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
    add_executable(${name} ${sources} ${main})
    target_link_libraries(${name} PRIVATE ${library} kdswap_warnings GTest::gtest
                          MPI::MPI_CXX nlohmann_json::nlohmann_json)
    target_compile_definitions(${name} PRIVATE
        KDSWAP_BINARY="$<TARGET_FILE:kdswap>"
        KDSWAP_MPIEXEC="${MPIEXEC_EXECUTABLE}"
        KDSWAP_MPIEXEC_FLAGS="${KDSWAP_MPIEXEC_FLAG_STRING}"
        KDSWAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        KDSWAP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
endfunction()

# A serial gtest run: `filter` selects the tests.
# Under the sanitizers every process runs 2 to 3 times slower and checks its leaks at exit, so
# each entry gets 30 minutes rather than 10.
if(KDSWAP_SANITIZE)
    set(KDSWAP_TEST_TIMEOUT 1800)
else()
    set(KDSWAP_TEST_TIMEOUT 600)
endif()
function(kdswap_unit_test name binary filter labels)
    add_test(NAME ${name} COMMAND ${binary} --gtest_filter=${filter})
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${KDSWAP_TEST_TIMEOUT})
endfunction()

# The same gtest filter under mpiexec at each rank count in `counts`.
function(kdswap_mpi_test name binary filter labels)
    foreach(np IN LISTS ARGN)
        # At one rank the tests that need two have nothing to run.
        set(selected ${filter})
        if(np EQUAL 1 AND filter STREQUAL "*")
            set(selected "-Strategies.HalfMessagesHalveTheColourBytes:GatherPieces.HostWithoutPieceAssemblesRenderRanks")
        endif()
        add_test(NAME ${name}_np${np}
                 COMMAND ${MPIEXEC_EXECUTABLE} ${KDSWAP_MPIEXEC_FLAGS} -n ${np}
                         $<TARGET_FILE:${binary}> --gtest_filter=${selected})
        set_tests_properties(${name}_np${np} PROPERTIES LABELS "${labels}" TIMEOUT 600
                             ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    endforeach()
endfunction()

# A Python test of Debian's /usr/bin/python3 (its python3-numpy, -matplotlib, -selenium).
find_program(KDSWAP_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT KDSWAP_PYTHON3)
    if(KDSWAP_REQUIRE_ALL)
        message(FATAL_ERROR "/usr/bin/python3 is missing (KDSWAP_REQUIRE_ALL=1): its tests "
                            "cannot run; scripts/setup.sh installs it")
    endif()
    message(WARNING "/usr/bin/python3 is missing: the Python tests are not registered")
endif()
function(kdswap_python_test name labels)
    if(NOT KDSWAP_PYTHON3)
        return()
    endif()
    add_test(NAME ${name} COMMAND ${KDSWAP_PYTHON3} ${ARGN})
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${KDSWAP_TEST_TIMEOUT}
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    if(KDSWAP_SKIP_CODE)
        set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE ${KDSWAP_SKIP_CODE})
    endif()
endfunction()

# --- The binaries each half needs ----------------------------------------------------------
if(KDSWAP_SANITIZE_TESTS)
    kdswap_test_binary(test_src src kdswap_core test_main.cpp)
    target_link_libraries(test_src PRIVATE PkgConfig::TURBOJPEG PkgConfig::HDF5)
    kdswap_test_binary(test_node node kdswap_node test_main.cpp)
endif()
kdswap_test_binary(test_compositor compositor kdswap_compositor mpi_test_main.cpp)
kdswap_test_binary(test_host host kdswap_host test_main.cpp)
add_dependencies(test_host kdswap)
if(NOT KDSWAP_SANITIZE)
    # The soaks' heap counter (preloaded by scripts/soak_measure.py; it wraps malloc, which the
    # sanitizers' own allocator does too).
    add_library(kdswap_heap_count SHARED soak/heap_count.cpp)
    target_link_libraries(kdswap_heap_count PRIVATE kdswap_warnings)
endif()
if(KDSWAP_SANITIZE)
    # Preloaded into the tests' processes by scripts/test.sh (the files say why).
    add_library(kdswap_keep_loaded SHARED sanitizers/keep_loaded.cpp)
    add_library(kdswap_handle_count SHARED sanitizers/handle_count.cpp)
    target_link_libraries(kdswap_handle_count PRIVATE MPI::MPI_CXX ${CMAKE_DL_LIBS})
endif()

# --- The sanitizer half (and all) -----------------------------------------------------------
if(KDSWAP_SANITIZE_TESTS)
    kdswap_unit_test(src_unit test_src "*" unit)
    kdswap_unit_test(node_unit test_node "*" unit)
    kdswap_unit_test(host_unit test_host "Unit*" unit)
    kdswap_mpi_test(compositor_mpi test_compositor "*" mpi 1 2 3 4 5)
    # The golden tests in three entries that ctest can run side by side. A sanitizer build
    # leaves the native bricks' and the styles' renders to host_golden_release (below).
    if(KDSWAP_RELEASE_TESTS)
        kdswap_unit_test(host_golden test_host "Golden.*" "golden;mpi")
    else()
        kdswap_unit_test(host_golden test_host
                         "Golden.*:-Golden.NativeBricksMatchTheSingleRankRender:Golden.EveryStyleIsRankInvariant"
                         "golden;mpi")
    endif()
    kdswap_unit_test(host_golden_fusion test_host "GoldenFusion.*:GoldenSeries.*" "golden;mpi")
    kdswap_unit_test(host_golden_geometry test_host "GoldenOrientation.*:GoldenPlacement.*"
                     "golden;mpi")
    kdswap_unit_test(host_badinput test_host "BadInput.*" badinput)
    kdswap_unit_test(host_faults test_host
                     "BadInputFaults.*:BadInputSignals.*:BadInputGenerate.*:BadInputBenchComposite.*"
                     badinput)
    # The watchdog's 4-s budget and the signal's 5-s bound hold for a rank that is not
    # stalled only if no other test takes the cores meanwhile.
    set_tests_properties(host_faults PROPERTIES RUN_SERIAL TRUE)
    kdswap_unit_test(host_control test_host "Control*" "control;mpi")
    # A fresh clone has no ctest cost data, and ctest would start the tests in the order above,
    # the two longest side by side and bad input after them alone. Their costs (seconds in a
    # CI run) start the longest first, so that the two lanes end together.
    set_tests_properties(host_golden PROPERTIES COST 280)
    set_tests_properties(host_golden_fusion PROPERTIES COST 260)
    set_tests_properties(host_badinput PROPERTIES COST 200)
    # The viewer's WebSocket protocol, spoken by hand (no browser): the server that faces the
    # network, under the sanitizers where this build has them.
    kdswap_python_test(web_protocol web ${CMAKE_CURRENT_SOURCE_DIR}/web/test_protocol.py
                       --kdswap $<TARGET_FILE:kdswap>
                       --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/web-protocol)
    if(KDSWAP_PYTHON3)
        set_tests_properties(web_protocol PROPERTIES RUN_SERIAL TRUE)  # SIGINT's 5-s bound
    endif()
    # The fuzz targets' seeds and regression inputs replayed through each target (the
    # libFuzzer build that mutates them is scripts/fuzz.sh's), in a sanitizer build only.
    if(KDSWAP_SANITIZE)
        include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/targets.cmake)
        foreach(target ${KDSWAP_FUZZ_TARGETS})
            add_executable(fuzz_replay_${target} fuzz/fuzz_${target}.cpp fuzz/replay_main.cpp)
            kdswap_link_fuzz_target(fuzz_replay_${target} ${target})
            add_test(NAME fuzz_replay_${target}
                     COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
            set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS fuzz TIMEOUT 300)
            if(target STREQUAL "hdf5")
                set_tests_properties(fuzz_replay_${target} PROPERTIES
                                     ENVIRONMENT "${KDSWAP_FUZZ_HDF5_ENVIRONMENT}")
            endif()
        endforeach()
    endif()
endif()

# --- The release half (and all) -------------------------------------------------------------
if(KDSWAP_RELEASE_TESTS)
    # 7 to 9 ranks: three swap rounds and the AVX2 blend kernels at the speed they are built
    # for (under the sanitizers they add 7 minutes for no new path).
    kdswap_mpi_test(compositor_mpi test_compositor "*" mpi 7 8 9)
    if(NOT KDSWAP_SANITIZE_TESTS)
        # What the optimised build checks that the sanitizer build cannot: the stored formats'
        # memory bounds at 288³ (compiled out under ASan, whose quarantine keeps freed slabs;
        # there the test reads each format at 96³) and a golden render of each method as -O3
        # builds it (the native bricks at 1 to 8 render ranks, every style in both methods).
        kdswap_unit_test(host_golden_release test_host
                         "Golden.NativeBricksMatchTheSingleRankRender:Golden.EveryStyleIsRankInvariant:Golden.EveryStoredFormatMatchesAndNoRankHoldsTheVolume"
                         "golden;mpi")
    endif()

    # Vector fields across ranks: streamlines and pathlines at 1, 2, 3 and 8 ranks, strokes at
    # host + 3 and host + 8 render ranks, a derived field's render, a stroke session, their bad
    # input. Mostly launches of up to 9 processes: in this half, which runs beside the
    # sanitizer build (its code's unit tests, tests/src/flow_*, run under the sanitizers).
    kdswap_unit_test(host_flow test_host
                     "Streamlines.*:BadInputStreamlines.*:UnitDerive*:Strokes.*:BadInputStrokes.*"
                     "flow;mpi")
    # The sources follow the root .clang-format.
    find_program(KDSWAP_CLANG_FORMAT clang-format)
    if(KDSWAP_CLANG_FORMAT)
        add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check
                 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
        set_tests_properties(format_check PROPERTIES LABELS format TIMEOUT 120)
    elseif(KDSWAP_REQUIRE_ALL)
        message(FATAL_ERROR "clang-format is missing (KDSWAP_REQUIRE_ALL=1): the format check "
                            "cannot run; scripts/setup.sh installs it")
    else()
        message(WARNING "clang-format is missing: the format check is not registered")
    endif()

    # scripts/scaling.py --smoke, here and across the namespace cluster (label cluster: root
    # and network namespaces).
    kdswap_python_test(scaling_smoke smoke
                       ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_scaling_smoke.py
                       --kdswap $<TARGET_FILE:kdswap>
                       --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/scaling-smoke)
    kdswap_python_test(cluster_scaling_smoke cluster
                       ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_scaling_smoke.py
                       --kdswap $<TARGET_FILE:kdswap> --netcluster
                       --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/scaling-smoke-netcluster)
    # The viewer in Debian's headless chromium through chromium-driver and python3-selenium.
    kdswap_python_test(web_viewer web ${CMAKE_CURRENT_SOURCE_DIR}/web/test_viewer.py
                       --kdswap $<TARGET_FILE:kdswap> --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/web)
    kdswap_python_test(web_viewer_strokes web ${CMAKE_CURRENT_SOURCE_DIR}/web/test_viewer_strokes.py
                       --kdswap $<TARGET_FILE:kdswap>
                       --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/web-strokes)
    # The soaks of docs/RELIABILITY.md#soak, long enough that a leak of 300 bytes a frame fails
    # (the heap's growth fitted in two halves after the warm-up, scripts/soak_measure.py): a
    # control session of 2,200 frames, and a viewer session of 1,700 with browsers coming and
    # going (5 of them taking control). Memory, descriptors, processes and exit codes are
    # judged; frame times are printed, not judged (speed is for the long soak, scripts/soak.sh).
    kdswap_python_test(soak_smoke smoke ${PROJECT_SOURCE_DIR}/scripts/soak.py --frames 2200
                       --no-check-times --kdswap $<TARGET_FILE:kdswap>)
    kdswap_python_test(web_soak_smoke web ${PROJECT_SOURCE_DIR}/scripts/soak_viewer.py
                       --frames 1700 --no-check-times --kdswap $<TARGET_FILE:kdswap>)
    # The desktop window under Xvfb (xvfb, xdotool and x11-apps from scripts/setup.sh).
    kdswap_python_test(window window ${CMAKE_CURRENT_SOURCE_DIR}/window/test_window.py
                       --kdswap $<TARGET_FILE:kdswap> --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/window)
    # Its drag must bring previews within 2 s: alone, as it would be on a user's machine.
    if(KDSWAP_PYTHON3)
        set_tests_properties(window PROPERTIES RUN_SERIAL TRUE)
    endif()

    # The compositor and golden tests across the nodes of scripts/netcluster.sh (network
    # namespaces joined by a bridge: TCP between nodes, shared memory inside one). Needs root.
    # Each test brings its nodes up and down.
    set(KDSWAP_ON_CLUSTER ${CMAKE_CURRENT_SOURCE_DIR}/cluster/on_cluster.sh)
    set(KDSWAP_NETCLUSTER ${PROJECT_SOURCE_DIR}/scripts/netcluster.sh)
    add_test(NAME cluster_compositor_2nodes
             COMMAND ${KDSWAP_ON_CLUSTER} 2 ${KDSWAP_NETCLUSTER} mpirun --oversubscribe -np 4
                     --map-by ppr:2:node $<TARGET_FILE:test_compositor>
                     --gtest_filter=-Strategies.InPlaceRoundsMatchTheReference)
    add_test(NAME cluster_compositor_4nodes
             COMMAND ${KDSWAP_ON_CLUSTER} 4 ${KDSWAP_NETCLUSTER} mpirun --oversubscribe -np 4
                     $<TARGET_FILE:test_compositor>)
    add_test(NAME cluster_golden_2nodes
             COMMAND ${KDSWAP_ON_CLUSTER} 2 $<TARGET_FILE:test_host>
                     --gtest_filter=Golden.NativeBricksMatchTheSingleRankRender:Golden.EveryStoredFormatMatchesAndNoRankHoldsTheVolume)
    add_test(NAME cluster_golden_4nodes
             COMMAND ${KDSWAP_ON_CLUSTER} 4 $<TARGET_FILE:test_host>
                     --gtest_filter=Golden.NativeBricksMatchTheSingleRankRender:Golden.SharedWindowAndMessagesAgreeExactly)
    set(cluster_tests cluster_compositor_2nodes cluster_compositor_4nodes cluster_golden_2nodes
                      cluster_golden_4nodes)
    set_tests_properties(${cluster_tests} PROPERTIES LABELS cluster TIMEOUT 600 RUN_SERIAL TRUE)
    if(KDSWAP_SKIP_CODE)
        set_tests_properties(${cluster_tests} PROPERTIES SKIP_RETURN_CODE ${KDSWAP_SKIP_CODE})
    endif()

    # IceT against the serial reference (only with -DKDSWAP_WITH_ICET=ON; tests/compositor/icet/
    # is a subfolder, so the compositor glob above does not take it).
    if(KDSWAP_WITH_ICET)
        kdswap_test_binary(test_icet compositor/icet kdswap_icet mpi_test_main.cpp)
        kdswap_mpi_test(icet_mpi test_icet "*" mpi 1 2 3 4 5 7 8 9)
    endif()
endif()

# --- The sanitizer run's environment (scripts/test.sh; docs/RELIABILITY.md#sanitizers) -------
# Every finding exits 23: undefined behaviour stops the process, an ASan error or a leak ends
# it, and so does an MPI or OSMesa handle left at the end (sanitizers/handle_count.cpp,
# preloaded into every process that runs MPI or OSMesa). Open MPI's own leaks are suppressed by
# library in sanitizers/lsan.supp.
#   plain     the tests without MPI or GL: the fast unwinder.
#   osmesa    node_unit: the same, its OSMesa contexts counted.
#   mpi       every test that runs MPI (the compositor's, and those that launch kdswap under
#             mpiexec): the fast unwinder (the slow one is ~60x slower through llvmpipe's LLVM
#             JIT, which allocates constantly, and twice as slow for the compositor's tests)
#             with every library kept loaded to the end (sanitizers/keep_loaded.cpp), so that
#             the fast stacks of the components Open MPI unloads at MPI_Finalize name them
#             (lsan.supp); GCC 12's LeakSanitizer misreads a dynamic TLS block of those
#             processes and crashes at exit unless it leaves __tls_get_addr alone
#             (intercept_tls_get_addr=0: such blocks are then scanned as heap reachable from
#             each thread's TLS).
function(kdswap_sanitizer_environment kind)
    set(asan "exitcode=23:detect_leaks=1")
    set(counted "$<TARGET_FILE:kdswap_handle_count>")
    if(kind STREQUAL "mpi")
        set(asan "${asan}:verify_asan_link_order=0:intercept_tls_get_addr=0")
        set(preload "LD_PRELOAD=$<TARGET_FILE:kdswap_keep_loaded>:${counted}")
    elseif(kind STREQUAL "osmesa")
        set(asan "${asan}:verify_asan_link_order=0")
        set(preload "LD_PRELOAD=${counted}")
    else()
        set(preload "")
    endif()
    foreach(test ${ARGN})
        get_test_property(${test} ENVIRONMENT environment)
        if(NOT environment)
            set(environment "")
        endif()
        # A test's own ASAN_OPTIONS (the HDF5 replay's allocator setting) goes after ours.
        set(own "")
        foreach(entry ${environment})
            if(entry MATCHES "^ASAN_OPTIONS=(.*)")
                set(own ":${CMAKE_MATCH_1}")
                list(REMOVE_ITEM environment "${entry}")
            endif()
        endforeach()
        list(APPEND environment "ASAN_OPTIONS=${asan}${own}"
             "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0"
             "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=23")
        if(preload)
            list(APPEND environment "${preload}")
        endif()
        set_tests_properties(${test} PROPERTIES ENVIRONMENT "${environment}")
    endforeach()
endfunction()
if(KDSWAP_SANITIZE)
    get_property(registered DIRECTORY PROPERTY TESTS)
    foreach(test ${registered})
        if(test STREQUAL "node_unit")
            kdswap_sanitizer_environment(osmesa ${test})
        elseif(test MATCHES "^(src_unit|fuzz_replay_.*|format_check)$")
            kdswap_sanitizer_environment(plain ${test})
        else()
            kdswap_sanitizer_environment(mpi ${test})
        endif()
    endforeach()
endif()
