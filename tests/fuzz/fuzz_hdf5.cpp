// HDF5 (.h5): libhdf5's superblock, object headers, B-trees and filters as kdswap reads them
// (the one volume-shaped dataset, its type, chunks and placement attributes), then every voxel.
#include "src/io/volume_io_detail.h"
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // In process: the library's crashes are the fuzzer's to see (scripts/fuzz.sh names them).
    kdswap::detail::setHdf5Isolation(false);
    kdswap::fuzz::openAndRead(kdswap::fuzz::writeInput("input.h5", data, size), nullptr);
    return 0;
}
