// The frame message's byte layout: params, then the tables, each a tagged record.
#include "src/frame_message.h"

#include <cstddef>
#include <cstring>

#include "src/log.h"
#include "src/wire.h"

namespace kdswap {
namespace {
enum FrameTag : std::uint32_t {
    kTagParams = 100,
    kTagTransfer,
    kTagGradientMax,
    kTagGradient,
    kTagLayerTable,
    kTagWeightTable,
    kTagTemporalTable,
    kTagGradientTable
};

// The byte of a bool or the int of an enum at `offset` of the params, read as bytes: a value
// outside the type's range must be refused before it is loaded as that type (undefined
// behaviour otherwise).
template <typename T>
T rawAt(const RenderParams& p, std::size_t offset) {
    T v;
    std::memcpy(&v, reinterpret_cast<const unsigned char*>(&p) + offset, sizeof v);
    return v;
}
}  // namespace

std::vector<char> encodeFrame(const FrameMessage& m) {
    ByteWriter w;
    w.put(kTagParams, m.params);
    w.putVector(kTagTransfer, m.transferTable);
    w.put(kTagGradientMax, m.gradientOpacity.max);
    w.putVector(kTagGradient, m.gradientOpacity.table);
    for (const auto& t : m.layerTables) w.putVector(kTagLayerTable, t);
    for (const auto& t : m.weightTables) w.putVector(kTagWeightTable, t);
    for (const auto& t : m.temporalTables) w.putVector(kTagTemporalTable, t);
    for (const auto& t : m.gradientTables) w.putVector(kTagGradientTable, t);
    return std::move(w.bytes());
}

FrameMessage decodeFrame(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    FrameMessage m;
    m.params = r.get<RenderParams>(kTagParams);
    // The fields this function reads itself. The rest of the params is trusted as our own
    // host's (it wrote them from validated options); the records around them are not.
    const int command = rawAt<int>(m.params, offsetof(RenderParams, command));
    if (command < 0 || command > static_cast<int>(FrameCommand::Load))
        throw Error(fmt("wire: frame command ", command, ", expected 0 to 3"));
    const unsigned char usesGradient = rawAt<unsigned char>(
        m.params, offsetof(RenderParams, style) + offsetof(VolumeStyle, gradientOpacity));
    if (usesGradient > 1)
        throw Error(fmt("wire: gradient-opacity flag ", int(usesGradient), ", expected 0 or 1"));
    m.transferTable = r.getVector<glm::vec4>(kTagTransfer);
    m.gradientOpacity.max = r.get<double>(kTagGradientMax);
    m.gradientOpacity.table = r.getVector<float>(kTagGradient);
    const int volumes = rawAt<int>(m.params, offsetof(RenderParams, volumeCount));
    if (volumes < 1 || volumes > kMaxVolumes)
        throw Error(fmt("wire: volume count ", volumes, ", expected 1 to ", kMaxVolumes));
    const unsigned char fused = rawAt<unsigned char>(m.params, offsetof(RenderParams, fused));
    if (fused > 1) throw Error(fmt("wire: fused flag ", int(fused), ", expected 0 or 1"));
    if (fused) {
        for (int i = 0; i < volumes; ++i)
            m.layerTables.push_back(r.getVector<glm::vec4>(kTagLayerTable));
        for (int i = 0; i < volumes; ++i)
            m.weightTables.push_back(r.getVector<float>(kTagWeightTable));
        for (int i = 0; i < volumes; ++i)
            m.temporalTables.push_back(r.getVector<glm::vec2>(kTagTemporalTable));
        for (int i = 0; i < volumes; ++i)
            m.gradientTables.push_back(r.getVector<float>(kTagGradientTable));
    }
    if (!r.done()) throw Error("wire: bytes after the frame message's last record");
    if (m.params.command == FrameCommand::Render) {
        if (static_cast<int>(m.transferTable.size()) != TransferFunction::kTableSize)
            throw Error(fmt("wire: the frame's transfer table has ", m.transferTable.size(),
                            " entries, expected ", TransferFunction::kTableSize));
        if (m.params.style.gradientOpacity &&
            static_cast<int>(m.gradientOpacity.table.size()) != GradientOpacity::kTableSize)
            throw Error(fmt("wire: the frame's gradient-opacity table has ",
                            m.gradientOpacity.table.size(), " entries, expected ",
                            GradientOpacity::kTableSize));
        for (int i = 0; i < static_cast<int>(m.layerTables.size()); ++i) {
            const std::size_t at = offsetof(RenderParams, layers) + i * sizeof(VolumeLayer);
            for (std::size_t flag : {offsetof(VolumeLayer, label), offsetof(VolumeLayer, visible),
                                     offsetof(VolumeLayer, temporal)})
                if (rawAt<unsigned char>(m.params, at + flag) > 1)
                    throw Error(fmt("wire: volume ", i, "'s flags: expected 0 or 1"));
            const VolumeLayer& layer = m.params.layers[i];
            const std::size_t n = m.layerTables[static_cast<std::size_t>(i)].size();
            const bool ok = layer.label
                                ? n >= 1 && n <= static_cast<std::size_t>(kMaxLabels)
                                : n == static_cast<std::size_t>(TransferFunction::kTableSize);
            if (!ok) throw Error(fmt("wire: volume ", i, "'s table has ", n, " entries"));
            const std::size_t w = m.weightTables[static_cast<std::size_t>(i)].size();
            if (layer.weightBy >= volumes || (layer.weightBy >= 0) != (w == kWeightTableSize))
                throw Error(fmt("wire: volume ", i, "'s weight (by ", layer.weightBy, ", ", w,
                                " entries) does not fit ", volumes, " volumes"));
            const std::size_t t = m.temporalTables[static_cast<std::size_t>(i)].size();
            if (layer.temporal != (t == kWeightTableSize))
                throw Error(fmt("wire: volume ", i, "'s temporal table has ", t, " entries"));
            const unsigned char layerGradient =
                rawAt<unsigned char>(m.params, at + offsetof(VolumeLayer, style) +
                                                   offsetof(VolumeStyle, gradientOpacity));
            const std::size_t g = m.gradientTables[static_cast<std::size_t>(i)].size();
            if (layerGradient > 1 ||
                (layerGradient == 1) !=
                    (g == static_cast<std::size_t>(GradientOpacity::kTableSize)))
                throw Error(
                    fmt("wire: volume ", i, "'s gradient-opacity table has ", g, " entries"));
        }
    }
    return m;
}

}  // namespace kdswap
