// What the host broadcasts to every rank at the top of a frame: the trivially copyable
// RenderParams, then the variable-size tables as tagged, length-prefixed records (wire.h) —
// the transfer-function table and, when the style uses it, the gradient-opacity table.
#pragma once

#include <glm/glm.hpp>
#include <map>
#include <vector>

#include "src/gradient_opacity.h"
#include "src/render_params.h"
#include "src/transfer_function.h"

namespace kdswap {

// Label values a label map's table may hold (0 … kMaxLabels − 1), and the entries of a weight
// map's table.
constexpr int kMaxLabels = 16384;
constexpr int kWeightTableSize = 256;

struct FrameMessage {
    RenderParams params;
    std::vector<glm::vec4> transferTable;  // TransferFunction::kTableSize entries (Render only)
    GradientOpacity
        gradientOpacity;  // one volume's table, filled when its style uses it (not fused)
    // The fused sample (params.fused): per volume its table — a scalar volume's
    // TransferFunction::kTableSize entries over its layer's range, a label map's one entry per
    // label value (1 to kMaxLabels) — and its weight table (weight fusion: kWeightTableSize
    // entries where the layer is weighted, else empty).
    std::vector<std::vector<glm::vec4>> layerTables;
    std::vector<std::vector<float>> weightTables;
    // Temporal enhancement: per volume (g, o) over the rate, kWeightTableSize entries where the
    // layer is temporal, else empty.
    std::vector<std::vector<glm::vec2>> temporalTables;
    // Gradient opacity: per volume GradientOpacity::kTableSize entries over |∇f| ∈ [0, the
    // layer style's gradientOpacityMax] where its style uses it, else empty.
    std::vector<std::vector<float>> gradientTables;
};

// The tables of the frames before, so that a frame sends only the tables that changed: the host
// keeps those it sent, every rank those it received, slot by slot (the transfer table, the
// gradient-opacity table, and each volume's four tables). A table byte for byte equal to its
// slot's last one travels as an "unchanged" record of the slot's number.
class TableCache {
  public:
    // Whether `bytes` bytes at `data` equal slot `slot`'s; when they do not, they become it.
    bool unchanged(int slot, const void* data, std::size_t bytes);
    void store(int slot, const void* data, std::size_t bytes);
    const std::vector<char>* find(int slot) const;  // nullptr: nothing stored yet

  private:
    std::map<int, std::vector<char>> slots_;
};

// Without `sent`, every table travels whole.
std::vector<char> encodeFrame(const FrameMessage& message, TableCache* sent = nullptr);
// Checks every record's tag and size, the tables' lengths and the params' fields it reads
// itself (the command, the gradient-opacity flag): malformed bytes throw kdswap::Error
// ("wire: …"). The other params are trusted as written by our own host. An "unchanged" record
// takes its table from `received` (an error without one, or when its slot is empty); every
// table read whole is stored there.
FrameMessage decodeFrame(const std::vector<char>& bytes, TableCache* received = nullptr);

}  // namespace kdswap
