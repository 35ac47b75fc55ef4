// The last step of a projection (MIP, MinIP, average), on the host once the compositor has
// combined the ranks' values: a pixel (value, count, 0, coverage) becomes the transfer
// function's premultiplied colour of its value (of value/count for the average), and stays
// transparent where no ray had a sample.
#pragma once

#include <glm/glm.hpp>

#include "src/render_style.h"
#include "src/transfer_function.h"

namespace kdswap {

glm::vec4 classifyProjected(Projection projection, const glm::vec4& raw,
                            const TransferFunction& tf);

// The same for `count` rgba32f pixels in place.
void classifyProjected(Projection projection, glm::vec4* pixels, std::size_t count,
                       const TransferFunction& tf);

}  // namespace kdswap
