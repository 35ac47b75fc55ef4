// What a frame gives each of its volumes' classification, for the brick renderer
// (node/volume_renderer.h): views of the frame message's tables, the same for one volume and
// for several. No GL here.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "src/frame_message.h"

namespace kdswap::node {

// Volume i's tables, for its layer params.layers[i]: its table (a scalar volume's
// TransferFunction::kTableSize entries over [tfRangeMin, tfRangeMax], a label map's one entry
// a label), and, null or empty where the layer does not use them, its weight, temporal and
// gradient-opacity tables (src/frame_message.h). Views: the vectors outlive the frame.
struct LayerTables {
    const std::vector<glm::vec4>* table = nullptr;
    const std::vector<float>* weight = nullptr;
    const std::vector<glm::vec2>* temporal = nullptr;
    const std::vector<float>* gradient = nullptr;
};

// The tables of every volume of `message`: one volume's transfer table and gradient-opacity
// table, or a fused frame's per-volume tables.
std::vector<LayerTables> layerTablesOf(const FrameMessage& message);

}  // namespace kdswap::node
