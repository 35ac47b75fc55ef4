// The frame message between ranks (src/frame_message.h, src/wire.h): tagged, length-prefixed
// records; malformed bytes must be refused with kdswap::Error, never read past the end.
#include <vector>

#include "src/frame_message.h"
#include "src/log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::vector<char> bytes(data, data + size);
    try {
        const kdswap::FrameMessage m = kdswap::decodeFrame(bytes);
        // What decodes must encode back to the same bytes.
        if (kdswap::encodeFrame(m) != bytes) __builtin_trap();
    } catch (const kdswap::Error&) {
    }
    return 0;
}
