// Classifying composited projection values (see projection.h).
#include "src/projection.h"

namespace kdswap {

glm::vec4 classifyProjected(Projection projection, const glm::vec4& raw,
                            const TransferFunction& tf) {
    if (projection == Projection::Composite) return raw;
    if (!(raw.a > 0.0f)) return glm::vec4(0.0f);
    const double v = projection == Projection::Average ? double(raw.r) / raw.g : raw.r;
    const glm::vec4 c = tf.lookup(v);
    return glm::vec4(glm::vec3(c) * c.a, c.a);
}

void classifyProjected(Projection projection, glm::vec4* pixels, std::size_t count,
                       const TransferFunction& tf) {
    if (projection == Projection::Composite) return;
    for (std::size_t i = 0; i < count; ++i)
        pixels[i] = classifyProjected(projection, pixels[i], tf);
}

}  // namespace kdswap
