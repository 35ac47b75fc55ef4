// What the host broadcasts to every rank at the top of a frame: the trivially copyable
// RenderParams, then the variable-size tables as tagged, length-prefixed records (wire.h) —
// the transfer-function table and, when the style uses it, the gradient-opacity table.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/gradient_opacity.h"
#include "src/render_params.h"
#include "src/transfer_function.h"

namespace kdswap {

struct FrameMessage {
    RenderParams params;
    std::vector<glm::vec4> transferTable;  // TransferFunction::kTableSize entries (Render only)
    GradientOpacity gradientOpacity;       // table filled when params.style.gradientOpacity

    TransferFunction transferFunction() const {
        return TransferFunction(params.tfRangeMin, params.tfRangeMax, transferTable);
    }
};

std::vector<char> encodeFrame(const FrameMessage& message);
// Checks every record's tag and size, the tables' lengths and the params' fields it reads
// itself (the command, the gradient-opacity flag): malformed bytes throw kdswap::Error
// ("wire: …"). The other params are trusted as written by our own host.
FrameMessage decodeFrame(const std::vector<char>& bytes);

}  // namespace kdswap
