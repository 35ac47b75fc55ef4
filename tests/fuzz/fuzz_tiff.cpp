// TIFF stacks (.tif): libtiff's directories as kdswap reads them, strips and tiles.
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    kdswap::fuzz::openAndRead(kdswap::fuzz::writeInput("input.tif", data, size), nullptr);
    return 0;
}
