// VTK XML image data (.vti): the XML header, base64, the block headers and the zlib and lz4
// blocks, appended or inline.
#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    kdswap::fuzz::openAndRead(kdswap::fuzz::writeInput("input.vti", data, size), nullptr);
    return 0;
}
