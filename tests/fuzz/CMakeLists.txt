# libFuzzer targets, one per parser (clang only; configure with -DKDSWAP_FUZZ=ON, which builds
# every library with -fsanitize=fuzzer-no-link,address,undefined: scripts/fuzz.sh does it).
# ctest -L fuzz runs each target over its seed corpus (tests/fuzz/corpus/<target>) and then
# fuzzes it for KDSWAP_FUZZ_SECONDS; new inputs go to the build folder, never the sources.
set(KDSWAP_FUZZ_SECONDS 5 CACHE STRING "Seconds each ctest fuzz entry fuzzes after its corpus")
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
add_custom_target(fuzz_all)
foreach(target ${KDSWAP_FUZZ_TARGETS})
    add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
    kdswap_link_fuzz_target(fuzz_${target} ${target})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${target})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
    file(MAKE_DIRECTORY ${work})
    # fuzz_hdf5 mutates inputs of libhdf5's own parser, which has memory errors on corrupt
    # files that kdswap cannot fix (docs/RELIABILITY.md): in ctest it runs its seeds only, so
    # that CI does not fail at random on the library's findings; scripts/fuzz.sh fuzzes it.
    set(fuzz_time -max_total_time=${KDSWAP_FUZZ_SECONDS})
    if(target STREQUAL "hdf5")
        set(fuzz_time -runs=0)
    endif()
    add_test(NAME fuzz_${target}
             COMMAND fuzz_${target} ${fuzz_time} -timeout=10
                     -rss_limit_mb=2048 -print_final_stats=1 ${work}
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 120)
    if(target STREQUAL "hdf5")
        set_tests_properties(fuzz_${target} PROPERTIES ENVIRONMENT "${KDSWAP_FUZZ_HDF5_ENVIRONMENT}")
    endif()
endforeach()

# The seed corpus generator (scripts/fuzz.sh --seeds rewrites tests/fuzz/corpus from it).
add_executable(fuzz_make_corpus ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE kdswap_core kdswap_warnings)
