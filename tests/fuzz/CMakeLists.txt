# libFuzzer targets, one per parser (clang only; configure with -DKDSWAP_FUZZ=ON, which builds
# every library with -fsanitize=fuzzer-no-link,address,undefined: scripts/fuzz.sh does it).
# ctest -L fuzz runs each target over its seed corpus (tests/fuzz/corpus/<target>) and then
# fuzzes it for KDSWAP_FUZZ_SECONDS; new inputs go to the build folder, never the sources.
set(KDSWAP_FUZZ_SECONDS 5 CACHE STRING "Seconds each ctest fuzz entry fuzzes after its corpus")
set(KDSWAP_FUZZ_TARGETS nifti nifti_gz nrrd vtk vti tiff hdf5 raw scene transfer_function frame_message control)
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
        # The library's allocations as glibc answers them (a size beyond memory returns null,
        # which libhdf5 handles) and its leak on a corrupt layout suppressed (lsan.supp).
        set_tests_properties(fuzz_${target} PROPERTIES ENVIRONMENT
            "ASAN_OPTIONS=allocator_may_return_null=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
    endif()
endforeach()

# The seed corpus generator (scripts/fuzz.sh --seeds rewrites tests/fuzz/corpus from it).
add_executable(fuzz_make_corpus ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE kdswap_core kdswap_warnings)
