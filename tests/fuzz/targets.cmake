# The fuzz targets, one per parser (tests/fuzz/fuzz_T.cpp), and what each links: shared by the
# libFuzzer build (tests/fuzz/CMakeLists.txt, clang) and the sanitizer build's replays of their
# corpora (tests/CMakeLists.txt, GCC).
set(KDSWAP_FUZZ_TARGETS nifti nifti_gz nrrd vtk vti tiff hdf5 raw scene transfer_function frame_message control)

function(kdswap_link_fuzz_target executable target)
    if(target STREQUAL "scene" OR target STREQUAL "control")
        target_link_libraries(${executable} PRIVATE kdswap_host kdswap_warnings)
    else()
        target_link_libraries(${executable} PRIVATE kdswap_core kdswap_warnings ZLIB::ZLIB)
    endif()
endfunction()

# fuzz_hdf5: the library's allocations as glibc answers them (a size beyond memory returns null,
# which libhdf5 handles) and its leak on a corrupt layout suppressed (lsan.supp).
set(KDSWAP_FUZZ_HDF5_ENVIRONMENT
    "ASAN_OPTIONS=allocator_may_return_null=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
