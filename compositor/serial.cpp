// The serial ordered-over reference: what every parallel strategy must reproduce.
#include "compositor/blend.h"
#include "compositor/compositor.h"
#include "src/log.h"

namespace kdswap::comp {

Image compositeSerial(const std::vector<Image>& frontToBack) {
    if (frontToBack.empty()) return {};
    const Image& first = frontToBack.front();
    for (const Image& image : frontToBack) {
        KDSWAP_CHECK_EQ(image.width(), first.width());
        KDSWAP_CHECK_EQ(image.height(), first.height());
        KDSWAP_CHECK_EQ(image.hasDepth(), first.hasDepth());
    }
    // Accumulate front to back: acc ← acc over image_i (over is associative, so this equals
    // any other bracketing up to rounding).
    Image acc = first;
    for (std::size_t i = 1; i < frontToBack.size(); ++i)
        blendRect(viewOf(acc), viewOf(frontToBack[i]), acc.bounds(), viewOf(acc));
    return acc;
}

}  // namespace kdswap::comp
