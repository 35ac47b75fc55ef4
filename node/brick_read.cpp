// The render ranks' regions, decoded once per node for compressed files (see brick_read.h).
//
// The plan every rank of a node computes alike from all their boxes: the union U of the
// non-empty boxes, cut in z into slabs of `depth` slices (depth·|U.x|·|U.y| floats ≈
// kSlabBytes). The decoder (node rank 0) reads the slabs in order (the stream goes forward
// only once) and sends each rank the part of each slab inside its box: one message a slab and
// rank, a status float and then the part's floats, which are the box's rows for that z range
// in the box's own order. A failed read sends status 1 to every rank still waiting, then the
// message, and every one throws it.
#include "node/brick_read.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "src/log.h"

namespace kdswap::node {
namespace {

constexpr int kTagSlab = 61, kTagFailureSize = 62, kTagFailure = 63;

Box3i unionOf(const std::vector<Box3i>& boxes) {
    Box3i u;
    bool any = false;
    for (const Box3i& b : boxes) {
        if (b.empty()) continue;
        u = any ? Box3i{glm::min(u.lo, b.lo), glm::max(u.hi, b.hi)} : b;
        any = true;
    }
    return u;
}

// The slices of `box` inside [z0, z1): the box with its z range cut.
Box3i sliceRange(const Box3i& box, int z0, int z1) {
    return {{box.lo.x, box.lo.y, std::max(box.lo.z, z0)},
            {box.hi.x, box.hi.y, std::min(box.hi.z, z1)}};
}

// Copies the voxels of `part` (inside both) from `slab` to `out`, in part's x-fastest order.
void copyPart(const VolumeRegion& slab, const Box3i& part, float* out) {
    const glm::ivec3 se = slab.box.extent();
    const int ex = part.extent().x;
    for (int z = part.lo.z; z < part.hi.z; ++z)
        for (int y = part.lo.y; y < part.hi.y; ++y, out += ex) {
            const std::size_t at = (static_cast<std::size_t>(z - slab.box.lo.z) * se.y +
                                    static_cast<std::size_t>(y - slab.box.lo.y)) *
                                       static_cast<std::size_t>(se.x) +
                                   static_cast<std::size_t>(part.lo.x - slab.box.lo.x);
            std::memcpy(out, slab.values.data() + at, sizeof(float) * static_cast<std::size_t>(ex));
        }
}

// Where the slices of `part` start in the region of `box` (part: box with a z range cut).
float* at(VolumeRegion& region, const Box3i& part) {
    const glm::ivec3 e = region.box.extent();
    return region.values.data() + static_cast<std::size_t>(part.lo.z - region.box.lo.z) *
                                      static_cast<std::size_t>(e.x) * static_cast<std::size_t>(e.y);
}

void decodeAndSend(const comp::Communicator& node, VolumeSeries& series, int step,
                   const std::vector<Box3i>& boxes, const Box3i& all, int depth,
                   VolumeRegion& mine) {
    comp::Requests sends;
    std::vector<std::vector<float>> parts(boxes.size());
    for (int z0 = all.lo.z; z0 < all.hi.z; z0 += depth) {
        const int z1 = std::min(z0 + depth, all.hi.z);
        VolumeRegion slab;
        std::string failure;
        try {
            slab = series.read({{all.lo.x, all.lo.y, z0}, {all.hi.x, all.hi.y, z1}}, step);
        } catch (const Error& e) {
            failure = e.what();
        }
        sends.wait();  // the last slab's parts went: their buffers can be filled again
        if (!failure.empty()) {
            // Every rank still waiting for a slab hears why, then all throw it.
            const float status = 1.0f;
            const std::uint64_t size = failure.size();
            for (int r = 1; r < node.size(); ++r) {
                const Box3i& b = boxes[static_cast<std::size_t>(r)];
                if (b.empty() || b.hi.z <= z0) continue;
                node.send(&status, sizeof status, r, kTagSlab);
                node.send(&size, sizeof size, r, kTagFailureSize);
                node.send(failure.data(), failure.size(), r, kTagFailure);
            }
            throw Error(failure);
        }
        for (int r = 0; r < node.size(); ++r) {
            const Box3i& b = boxes[static_cast<std::size_t>(r)];
            const Box3i part = sliceRange(b, z0, z1);
            if (b.empty() || part.empty()) continue;
            if (r == 0) {
                copyPart(slab, part, at(mine, part));
                continue;
            }
            std::vector<float>& out = parts[static_cast<std::size_t>(r)];
            out.resize(1 + static_cast<std::size_t>(part.voxelCount()));
            out[0] = 0.0f;  // status: the voxels follow
            copyPart(slab, part, out.data() + 1);
            node.isend(out.data(), sizeof(float) * out.size(), r, kTagSlab, sends);
        }
    }
    sends.wait();
}

void receive(const comp::Communicator& node, const Box3i& box, const Box3i& all, int depth,
             VolumeRegion& mine) {
    std::vector<float> buffer;
    for (int z0 = all.lo.z; z0 < all.hi.z; z0 += depth) {
        const Box3i part = sliceRange(box, z0, std::min(z0 + depth, all.hi.z));
        if (part.empty()) continue;
        buffer.resize(1 + static_cast<std::size_t>(part.voxelCount()));
        node.recv(buffer.data(), sizeof(float) * buffer.size(), 0, kTagSlab);
        if (buffer[0] != 0.0f) {
            std::uint64_t size = 0;
            node.recv(&size, sizeof size, 0, kTagFailureSize);
            std::string failure(size, '\0');
            node.recv(&failure[0], size, 0, kTagFailure);
            throw Error(failure);
        }
        std::memcpy(at(mine, part), buffer.data() + 1,
                    sizeof(float) * static_cast<std::size_t>(part.voxelCount()));
    }
}

}  // namespace

long long readBufferBytes(const VolumeSeries& series) {
    if (!series.sequential()) return series.bufferBytes();
    // The decoder's slab and the parts copied out of it (at most a slab again), at least one
    // slice (bufferBytes holds one) each.
    return series.bufferBytes() + 2 * (kSlabBytes + series.bufferBytes());
}

VolumeRegion readRegion(const comp::Communicator& comm, VolumeSeries& series, const Box3i& box,
                        int step) {
    const auto alone = [&] { return box.empty() ? VolumeRegion{} : series.read(box, step); };
    // The same on every rank (the same files): the collective path or none.
    if (!series.sequential() || comm.size() == 1) return alone();
    const comp::NodeCommunicator nodeComm(comm);
    const comp::Communicator& node = nodeComm.comm();
    if (node.size() == 1) return alone();

    // 1. Every rank's box to every rank of the node, and the plan they all derive from them.
    const std::array<int, 6> own = {box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z};
    std::vector<int> flat(6 * static_cast<std::size_t>(node.size()));
    node.allGather(own.data(), sizeof own, flat.data());
    std::vector<Box3i> boxes(static_cast<std::size_t>(node.size()));
    for (std::size_t r = 0; r < boxes.size(); ++r)
        boxes[r] = {{flat[6 * r], flat[6 * r + 1], flat[6 * r + 2]},
                    {flat[6 * r + 3], flat[6 * r + 4], flat[6 * r + 5]}};
    const Box3i all = unionOf(boxes);
    if (all.empty()) return {};
    const long long sliceBytes = 4LL * all.extent().x * all.extent().y;
    const int depth = static_cast<int>(std::clamp<long long>(kSlabBytes / sliceBytes, 1, 1 << 16));

    // 2. The decoder reads and sends the slabs; the others receive their parts.
    VolumeRegion mine;
    if (!box.empty()) {
        mine.box = box;
        mine.values.resize(static_cast<std::size_t>(box.voxelCount()));
    }
    if (node.rank() == 0)
        decodeAndSend(node, series, step, boxes, all, depth, mine);
    else if (!box.empty())
        receive(node, box, all, depth, mine);
    return mine;
}

}  // namespace kdswap::node
