# One GoogleTest binary per module, labelled for ctest (-L unit|mpi|golden|badinput).
find_package(GTest REQUIRED)

set(KDSWAP_MPIEXEC_FLAGS --oversubscribe)
execute_process(COMMAND id -u OUTPUT_VARIABLE KDSWAP_UID OUTPUT_STRIP_TRAILING_WHITESPACE)
if(KDSWAP_UID STREQUAL "0")
    list(APPEND KDSWAP_MPIEXEC_FLAGS --allow-run-as-root)
endif()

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
# Under the sanitizers every process runs 2 to 3 times slower and checks its leaks at exit: the
# golden tests take ~10 minutes there.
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
        add_test(NAME ${name}_np${np}
                 COMMAND ${MPIEXEC_EXECUTABLE} ${KDSWAP_MPIEXEC_FLAGS} -n ${np}
                         $<TARGET_FILE:${binary}> --gtest_filter=${filter})
        set_tests_properties(${name}_np${np} PROPERTIES LABELS "${labels}" TIMEOUT 600
                             ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    endforeach()
endfunction()

string(JOIN " " KDSWAP_MPIEXEC_FLAG_STRING ${KDSWAP_MPIEXEC_FLAGS})
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

kdswap_test_binary(test_src src kdswap_core test_main.cpp)
target_link_libraries(test_src PRIVATE PkgConfig::TURBOJPEG PkgConfig::HDF5)
kdswap_test_binary(test_compositor compositor kdswap_compositor mpi_test_main.cpp)
kdswap_test_binary(test_node node kdswap_node test_main.cpp)
kdswap_test_binary(test_host host kdswap_host test_main.cpp)
add_dependencies(test_host kdswap)
if(KDSWAP_SANITIZE)
    # Preloaded into the host tests' processes by scripts/test.sh --sanitize (the file says why).
    add_library(kdswap_keep_loaded SHARED sanitizers/keep_loaded.cpp)
endif()

kdswap_unit_test(src_unit test_src "*" unit)
kdswap_mpi_test(compositor_mpi test_compositor "*" mpi 1 2 3 4 5 7 8 9)
kdswap_unit_test(node_unit test_node "*" unit)
kdswap_unit_test(host_unit test_host "Unit*" unit)
kdswap_unit_test(host_golden test_host "Golden*" "golden;mpi")
kdswap_unit_test(host_badinput test_host "BadInput*" badinput)
kdswap_unit_test(host_control test_host "Control*" "control;mpi")

# The sources follow the root .clang-format (skipped where clang-format is not installed).
find_program(KDSWAP_CLANG_FORMAT clang-format)
if(KDSWAP_CLANG_FORMAT)
    add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(format_check PROPERTIES LABELS format TIMEOUT 120)
endif()

# scripts/scaling.py --smoke, checked by a python script; Debian's /usr/bin/python3 because it
# needs python3-numpy and python3-matplotlib (setup.sh installs them; skipped, exit 77, without).
if(EXISTS /usr/bin/python3)
    add_test(NAME scaling_smoke
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_scaling_smoke.py
                     --kdswap $<TARGET_FILE:kdswap>
                     --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/scaling-smoke)
    set_tests_properties(scaling_smoke PROPERTIES LABELS smoke TIMEOUT 600 SKIP_RETURN_CODE 77
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    # The same across the namespace cluster (label cluster: root and network namespaces).
    add_test(NAME cluster_scaling_smoke
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_scaling_smoke.py
                     --kdswap $<TARGET_FILE:kdswap> --netcluster
                     --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/scaling-smoke-netcluster)
    set_tests_properties(cluster_scaling_smoke PROPERTIES LABELS cluster TIMEOUT 600
                         SKIP_RETURN_CODE 77 ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# The viewer in Debian's headless chromium through chromium-driver and python3-selenium
# (installed by setup.sh; skipped, exit 77, where they are not).
if(EXISTS /usr/bin/python3)
    add_test(NAME web_viewer
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/test_viewer.py
                     --kdswap $<TARGET_FILE:kdswap> --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/web)
    set_tests_properties(web_viewer PROPERTIES LABELS web TIMEOUT 600 SKIP_RETURN_CODE 77
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    add_test(NAME web_protocol
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/test_protocol.py
                     --kdswap $<TARGET_FILE:kdswap> --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/web-protocol)
    set_tests_properties(web_protocol PROPERTIES LABELS web TIMEOUT 600
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    # The soaks of docs/RELIABILITY.md, short: a control session of 500 frames, and a viewer
    # session of 500 with 5 browsers coming and going (2 of them taking control, the first in
    # the second cycle), each judged after 300 frames (one cycle of the sizes, every event
    # once). Memory, descriptors, processes and exit codes are judged; frame times are printed,
    # not judged (speed is for the full soak to report).
    add_test(NAME soak_smoke
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/soak.py --frames 500
                     --no-check-times --kdswap $<TARGET_FILE:kdswap>)
    set_tests_properties(soak_smoke PROPERTIES LABELS smoke TIMEOUT 600
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    add_test(NAME web_soak_smoke
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/soak_viewer.py --frames 500
                     --warm-up 300 --handover-every 2 --no-check-times
                     --kdswap $<TARGET_FILE:kdswap>)
    set_tests_properties(web_soak_smoke PROPERTIES LABELS web TIMEOUT 600 SKIP_RETURN_CODE 77
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
    # The desktop window under Xvfb (xvfb, xdotool and x11-apps from scripts/setup.sh).
    add_test(NAME window
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/window/test_window.py
                     --kdswap $<TARGET_FILE:kdswap> --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/window)
    set_tests_properties(window PROPERTIES LABELS window TIMEOUT 600
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# The compositor and golden tests across the nodes of scripts/netcluster.sh (network
# namespaces joined by a bridge: TCP between nodes, shared memory inside one). Needs root;
# skipped (77) without it. Each test brings its nodes up and down.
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
set_tests_properties(cluster_compositor_2nodes cluster_compositor_4nodes cluster_golden_2nodes
                     cluster_golden_4nodes PROPERTIES LABELS cluster TIMEOUT 600
                     SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# IceT against the serial reference (only with -DKDSWAP_WITH_ICET=ON; tests/compositor/icet/ is
# a subfolder, so the compositor glob above does not take it).
if(KDSWAP_WITH_ICET)
    kdswap_test_binary(test_icet compositor/icet kdswap_icet mpi_test_main.cpp)
    kdswap_mpi_test(icet_mpi test_icet "*" mpi 1 2 3 4 5 7 8 9)
endif()
