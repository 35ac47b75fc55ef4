// The frame message's tables, volume by volume (see layer_tables.h).
#include "node/layer_tables.h"

namespace kdswap::node {

std::vector<LayerTables> layerTablesOf(const FrameMessage& m) {
    std::vector<LayerTables> tables;
    if (!m.params.fused) {
        LayerTables t;
        t.table = &m.transferTable;
        if (m.params.layers[0].style.gradientOpacity) t.gradient = &m.gradientOpacity.table;
        tables.push_back(t);
        return tables;
    }
    for (int i = 0; i < m.params.volumeCount; ++i) {
        const auto at = static_cast<std::size_t>(i);
        LayerTables t;
        t.table = &m.layerTables[at];
        if (at < m.weightTables.size()) t.weight = &m.weightTables[at];
        if (at < m.temporalTables.size()) t.temporal = &m.temporalTables[at];
        if (at < m.gradientTables.size()) t.gradient = &m.gradientTables[at];
        tables.push_back(t);
    }
    return tables;
}

}  // namespace kdswap::node
