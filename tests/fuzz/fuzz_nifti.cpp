// NIfTI-1/2 single files (.nii): header and data.
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    kdswap::fuzz::openAndRead(kdswap::fuzz::writeInput("input.nii", data, size), nullptr);
    return 0;
}
