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
    kTagGradientTable,
    kTagUnchanged  // a table equal to its slot's last one: the slot's number
};

// Slots of the table cache: the transfer and gradient-opacity tables, then per volume its four.
constexpr int kSlotTransfer = 0, kSlotGradient = 1;
int layerSlot(int kind, int volume) { return 2 + kind * kMaxVolumes + volume; }

// Tables smaller than this always travel whole: an "unchanged" record would save nothing.
constexpr std::size_t kSmallestCached = 64;

template <typename T>
void putTable(ByteWriter& w, std::uint32_t tag, int slot, const std::vector<T>& table,
              TableCache* sent) {
    const std::size_t bytes = table.size() * sizeof(T);
    if (sent && bytes >= kSmallestCached && sent->unchanged(slot, table.data(), bytes)) {
        w.put(kTagUnchanged, static_cast<std::uint32_t>(slot));
        return;
    }
    if (sent) sent->store(slot, table.data(), bytes);
    w.putVector(tag, table);
}

template <typename T>
std::vector<T> getTable(ByteReader& r, std::uint32_t tag, int slot, TableCache* received) {
    if (received && r.at(kTagUnchanged)) {
        const std::uint32_t got = r.get<std::uint32_t>(kTagUnchanged);
        if (got != static_cast<std::uint32_t>(slot))
            throw Error(fmt("wire: an unchanged table for slot ", got, " where slot ", slot,
                            " was expected"));
        const std::vector<char>* last = received->find(slot);
        if (!last || last->size() % sizeof(T) != 0)
            throw Error(fmt("wire: table slot ", slot, " is unchanged, but none came before"));
        std::vector<T> table(last->size() / sizeof(T));
        if (!table.empty()) std::memcpy(table.data(), last->data(), last->size());
        return table;
    }
    std::vector<T> table = r.getVector<T>(tag);
    if (received) received->store(slot, table.data(), table.size() * sizeof(T));
    return table;
}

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

bool TableCache::unchanged(int slot, const void* data, std::size_t bytes) {
    const auto it = slots_.find(slot);
    if (it != slots_.end() && it->second.size() == bytes &&
        (bytes == 0 || std::memcmp(it->second.data(), data, bytes) == 0))
        return true;
    store(slot, data, bytes);
    return false;
}

void TableCache::store(int slot, const void* data, std::size_t bytes) {
    const char* p = static_cast<const char*>(data);
    slots_[slot].assign(p, p + bytes);
}

const std::vector<char>* TableCache::find(int slot) const {
    const auto it = slots_.find(slot);
    return it == slots_.end() ? nullptr : &it->second;
}

std::vector<char> encodeFrame(const FrameMessage& m, TableCache* sent) {
    ByteWriter w;
    w.put(kTagParams, m.params);
    putTable(w, kTagTransfer, kSlotTransfer, m.transferTable, sent);
    w.put(kTagGradientMax, m.gradientOpacity.max);
    putTable(w, kTagGradient, kSlotGradient, m.gradientOpacity.table, sent);
    const auto layers = [&](std::uint32_t tag, int kind, const auto& tables) {
        for (std::size_t i = 0; i < tables.size(); ++i)
            putTable(w, tag, layerSlot(kind, static_cast<int>(i)), tables[i], sent);
    };
    layers(kTagLayerTable, 0, m.layerTables);
    layers(kTagWeightTable, 1, m.weightTables);
    layers(kTagTemporalTable, 2, m.temporalTables);
    layers(kTagGradientTable, 3, m.gradientTables);
    return std::move(w.bytes());
}

FrameMessage decodeFrame(const std::vector<char>& bytes, TableCache* received) {
    ByteReader r(bytes);
    FrameMessage m;
    m.params = r.get<RenderParams>(kTagParams);
    // The fields this function reads itself. The rest of the params is trusted as our own
    // host's (it wrote them from validated options); the records around them are not.
    const int command = rawAt<int>(m.params, offsetof(RenderParams, command));
    if (command < 0 || command > static_cast<int>(FrameCommand::Load))
        throw Error(fmt("wire: frame command ", command, ", expected 0 to 3"));
    const unsigned char usesGradient = rawAt<unsigned char>(
        m.params, offsetof(RenderParams, layers) + offsetof(VolumeLayer, style) +
                      offsetof(VolumeStyle, gradientOpacity));
    if (usesGradient > 1)
        throw Error(fmt("wire: gradient-opacity flag ", int(usesGradient), ", expected 0 or 1"));
    m.transferTable = getTable<glm::vec4>(r, kTagTransfer, kSlotTransfer, received);
    m.gradientOpacity.max = r.get<double>(kTagGradientMax);
    m.gradientOpacity.table = getTable<float>(r, kTagGradient, kSlotGradient, received);
    const int volumes = rawAt<int>(m.params, offsetof(RenderParams, volumeCount));
    if (volumes < 1 || volumes > kMaxVolumes)
        throw Error(fmt("wire: volume count ", volumes, ", expected 1 to ", kMaxVolumes));
    const unsigned char fused = rawAt<unsigned char>(m.params, offsetof(RenderParams, fused));
    if (fused > 1) throw Error(fmt("wire: fused flag ", int(fused), ", expected 0 or 1"));
    if (fused) {
        for (int i = 0; i < volumes; ++i)
            m.layerTables.push_back(
                getTable<glm::vec4>(r, kTagLayerTable, layerSlot(0, i), received));
        for (int i = 0; i < volumes; ++i)
            m.weightTables.push_back(
                getTable<float>(r, kTagWeightTable, layerSlot(1, i), received));
        for (int i = 0; i < volumes; ++i)
            m.temporalTables.push_back(
                getTable<glm::vec2>(r, kTagTemporalTable, layerSlot(2, i), received));
        for (int i = 0; i < volumes; ++i)
            m.gradientTables.push_back(
                getTable<float>(r, kTagGradientTable, layerSlot(3, i), received));
    }
    if (!r.done()) throw Error("wire: bytes after the frame message's last record");
    if (m.params.command == FrameCommand::Render) {
        if (static_cast<int>(m.transferTable.size()) != TransferFunction::kTableSize)
            throw Error(fmt("wire: the frame's transfer table has ", m.transferTable.size(),
                            " entries, expected ", TransferFunction::kTableSize));
        // One volume's gradient-opacity table (a fused frame's are gradientTables).
        if (!m.params.fused && m.params.layers[0].style.gradientOpacity &&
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
