// The frame message's byte layout: params, then the tables, each a tagged record.
#include "src/frame_message.h"

#include "src/log.h"
#include "src/wire.h"

namespace kdswap {
namespace {
enum FrameTag : std::uint32_t { kTagParams = 100, kTagTransfer, kTagGradientMax, kTagGradient };
}  // namespace

std::vector<char> encodeFrame(const FrameMessage& m) {
    ByteWriter w;
    w.put(kTagParams, m.params);
    w.putVector(kTagTransfer, m.transferTable);
    w.put(kTagGradientMax, m.gradientOpacity.max);
    w.putVector(kTagGradient, m.gradientOpacity.table);
    return std::move(w.bytes());
}

FrameMessage decodeFrame(const std::vector<char>& bytes) {
    ByteReader r(bytes);
    FrameMessage m;
    m.params = r.get<RenderParams>(kTagParams);
    m.transferTable = r.getVector<glm::vec4>(kTagTransfer);
    m.gradientOpacity.max = r.get<double>(kTagGradientMax);
    m.gradientOpacity.table = r.getVector<float>(kTagGradient);
    KDSWAP_CHECK(r.done());
    if (m.params.command == FrameCommand::Render) {
        KDSWAP_CHECK_EQ(static_cast<int>(m.transferTable.size()), TransferFunction::kTableSize);
        if (m.params.style.gradientOpacity)
            KDSWAP_CHECK_EQ(static_cast<int>(m.gradientOpacity.table.size()),
                            GradientOpacity::kTableSize);
    }
    return m;
}

}  // namespace kdswap
