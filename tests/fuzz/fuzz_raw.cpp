// The raw layout check: the first 16 bytes choose the layout (dims up to 64 each, type, byte
// order, header skip up to 255), the rest is the file.
#include <cstring>

#include "tests/fuzz/fuzz_input.h"
#include "tests/fuzz/fuzz_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 16) return 0;
    kdswap::RawLayout layout;
    // Signed, and up to 64 or beyond: zero, negative and absurd dims must be refused too.
    std::int16_t d[3];
    std::memcpy(d, data, sizeof d);
    layout.dims = glm::ivec3(d[0], d[1], d[2]);
    layout.type = static_cast<kdswap::ScalarType>(data[6] % 8);
    layout.bigEndian = data[7] & 1;
    layout.skipBytes = static_cast<long long>(data[8]) - (data[9] & 1 ? 16 : 0);
    float s[1];
    std::memcpy(s, data + 10, sizeof s);
    layout.spacing = glm::dvec3(s[0], 1.0, 1.0);
    const std::string path = kdswap::fuzz::writeInput("input.raw", data + 16, size - 16);
    kdswap::fuzz::openAndRead(path, &layout);
    return 0;
}
