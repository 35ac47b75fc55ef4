// The last step of a projection (MIP, MinIP, average), on the host once the compositor has
// combined the ranks' values: a pixel (value, count, 0, coverage) becomes the transfer
// function's premultiplied colour of its value (of value/count for the average), and stays
// transparent where no ray had a sample.
#pragma once

#include <glm/glm.hpp>

#include "src/frame_message.h"
#include "src/render_style.h"
#include "src/transfer_function.h"

namespace kdswap {

glm::vec4 classifyProjected(Projection projection, const glm::vec4& raw,
                            const TransferFunction& tf);

// The same for `count` rgba32f pixels in place.
void classifyProjected(Projection projection, glm::vec4* pixels, std::size_t count,
                       const TransferFunction& tf);

// Fused projections (message.params.fused, every volume with the projection of
// message.params.layers[0].style; docs/fusion.md). A pixel holds in component i < volumeCount ≤ 3
// volume i's projected value — MIP/MinIP: its max/min, ∓FLT_MAX where its box gave the ray no
// sample; average: its sum — and in a the coverage (1; average: the samples of the ray that some
// visible volume had, each volume's sum divided by it). Each visible volume's value is
// classified by its own table (a label map's entry), weighted (weight fusion) by its weighting
// volume's projected value, and the volumes combine by the fusion mode's rule with their
// classified opacities: intermix (alternate too: a projection takes every sample), weight and
// channels as opacity-weighted colour and opacity 1 − Π(1 − α_i), channels with volume i in
// colour channel i; priority the most opaque. The result is premultiplied.
void classifyFusedProjected(const FrameMessage& message, glm::vec4* pixels, std::size_t count);

}  // namespace kdswap
