// Transfer-function JSON (ParaView presets and points) and gradient-opacity points: parsed,
// then sampled into the renderer's table as the host does.
#include <string>

#include "src/log.h"
#include "src/transfer_function.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const kdswap::TransferFunctionSpec spec = kdswap::parseTransferFunction(text, "tf.json");
        const kdswap::TransferFunction tf(spec);
        (void)tf.maxOpacity(tf.rangeMin(), tf.rangeMax());
    } catch (const kdswap::Error&) {
    }
    try {
        const auto points = kdswap::parseOpacityPoints(text, "go.json");
        if (!points.empty()) (void)kdswap::evaluateOpacity(points, points.front().x);
    } catch (const kdswap::Error&) {
    }
    return 0;
}
