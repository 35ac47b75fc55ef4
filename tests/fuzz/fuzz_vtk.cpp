// Legacy VTK files (.vtk): structured points header and data, binary or ASCII.
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    kdswap::fuzz::openAndRead(kdswap::fuzz::writeInput("input.vtk", data, size), nullptr);
    return 0;
}
