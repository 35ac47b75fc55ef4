// The parameters of one frame, broadcast by the host at the top of every frame. RenderParams
// is trivially copyable and goes as bytes; variable-size payloads (the transfer-function
// table) follow as tagged, length-prefixed byte streams (see wire.h).
#pragma once

#include <glm/glm.hpp>
#include <type_traits>

#include "src/camera.h"

namespace kdswap {

enum class FrameCommand : int { Render = 0, Quit = 1, Abort = 2 };

struct RenderParams {
    FrameCommand command = FrameCommand::Render;
    int frame = 0;
    int width = 512;
    int height = 512;
    Camera camera;
    double sampleDistance = 1.0;       // world units between slicing planes
    double opacityUnitDistance = 1.0;  // α' = 1 − (1 − α)^(Δs/u)
    double tfRangeMin = 0.0;           // the table that follows covers [min, max]
    double tfRangeMax = 1.0;
    bool withDepth = false;
    float depthThreshold = 0.5f;  // sample opacity that counts as the first opaque hit
};
static_assert(std::is_trivially_copyable_v<RenderParams>);

}  // namespace kdswap
