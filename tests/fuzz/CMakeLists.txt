# libFuzzer targets, one per parser (clang only; configure with -DKDSWAP_FUZZ=ON, which builds
# every library with -fsanitize=fuzzer-no-link,address,undefined: scripts/fuzz.sh does it).
# ctest -L fuzz runs each target over its seed corpus (tests/fuzz/corpus/<target>) and then
# fuzzes it for KDSWAP_FUZZ_SECONDS; new inputs go to the build folder, never the sources.
set(KDSWAP_FUZZ_SECONDS 5 CACHE STRING "Seconds each ctest fuzz entry fuzzes after its corpus")
set(KDSWAP_FUZZ_TARGETS nifti nifti_gz nrrd vtk vti tiff raw scene transfer_function frame_message control)
add_custom_target(fuzz_all)
foreach(target ${KDSWAP_FUZZ_TARGETS})
    add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
    if(target STREQUAL "scene" OR target STREQUAL "control")
        target_link_libraries(fuzz_${target} PRIVATE kdswap_host kdswap_warnings)
    else()
        target_link_libraries(fuzz_${target} PRIVATE kdswap_core kdswap_warnings ZLIB::ZLIB)
    endif()
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${target})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME fuzz_${target}
             COMMAND fuzz_${target} -max_total_time=${KDSWAP_FUZZ_SECONDS} -timeout=10
                     -rss_limit_mb=2048 -print_final_stats=1 ${work}
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()

# The seed corpus generator (scripts/fuzz.sh --seeds rewrites tests/fuzz/corpus from it).
add_executable(fuzz_make_corpus ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE kdswap_core kdswap_warnings)
