// The gather (contract in compositor/gather.h): one small gather of who holds what, then point
// to point rows straight between the frames, and the root clears what no active part covers.
#include "compositor/gather.h"

#include <cstddef>
#include <utility>
#include <vector>

#include "compositor/frame_clear.h"
#include "compositor/pixel_kernels.h"
#include "src/log.h"

namespace kdswap::comp {

void gatherInPlace(const Communicator& comm, int root, const CompositeResult& result, Frame& image,
                   const SharedFrames* shared, bool halfMessages) {
    constexpr int kTagColour = 8900, kTagDepth = 8901, kTagGo = 8902;
    const std::size_t bpp = bytesPerPixel(image.format);
    const int w = image.width;
    const bool withDepth = !image.depth.empty();
    KDSWAP_CHECK(!shared || shared->size() == comm.size());
    // Half colours from a rank that does not share root's node (as the composite's messages).
    const auto halfFrom = [&](int r) {
        return halfMessages && image.format == PixelFormat::Rgba32f &&
               !(shared && shared->local(r) && shared->local(root));
    };
    // Only the active part of the region travels; the rest of the region is transparent.
    struct Parts {
        Rect region, sent;
        int delivered = 0;
    };
    const Rect region = result.region.empty() ? Rect{} : result.region;
    const Parts mine{region, region.intersect(image.active), result.delivered ? 1 : 0};
    KDSWAP_CHECK(!result.delivered || shared);
    std::vector<Parts> parts(comm.rank() == root ? comm.size() : 0);
    // Also the "done" signal of delivered results: sent after their last stores (composite()
    // ends with a sync), so root may read them after its own sync.
    comm.gather(&mine, sizeof mine, parts.data(), root);
    if (comm.rank() != root) {
        const Rect& s = mine.sent;
        if (s.empty() || mine.delivered) return;
        Requests sending;
        const std::size_t start = static_cast<std::size_t>(s.y0) * w + s.x0;
        std::vector<std::uint16_t> halves;
        if (halfFrom(comm.rank())) {
            const std::size_t rowValues = 4 * static_cast<std::size_t>(s.width());
            halves.resize(rowValues * s.height());
            for (int y = 0; y < s.height(); ++y)
                floatsToHalves(reinterpret_cast<const float*>(image.color.data()) +
                                   4 * (start + static_cast<std::size_t>(y) * w),
                               halves.data() + y * rowValues, rowValues);
            comm.isend(halves.data(), halves.size() * sizeof(std::uint16_t), root, kTagColour,
                       sending);
        } else {
            comm.isendRows(image.color.data() + start * bpp, s.height(), s.width() * bpp, w * bpp,
                           root, kTagColour, sending);
        }
        if (withDepth)
            comm.isendRows(image.depth.data() + start, s.height(), s.width() * 4, w * 4, root,
                           kTagDepth, sending);
        // Root says "posted" once its receives are: until then it may be late (the host still
        // busy with the last frame) and this wait may sleep; after it the transfer is under way,
        // and a sender that slept would move a piece sent in fragments (strided rows, TCP) one
        // fragment a sleep.
        char go = 0;
        Requests posted;
        comm.irecv(&go, 1, root, kTagGo, posted);
        posted.wait();
        sending.wait(Partners::Present);
        return;
    }
    if (shared) shared->sync();
    const Rect frame{0, 0, w, image.height};
    long long covered = 0;
    bool anyDelivered = false;
    for (int r = 0; r < comm.size(); ++r) {
        KDSWAP_CHECK(parts[r].region.intersect(frame) == parts[r].region);
        for (int q = r + 1; q < comm.size(); ++q)
            KDSWAP_CHECK(parts[r].region.intersect(parts[q].region).empty());
        covered += parts[r].region.area();
        anyDelivered = anyDelivered || parts[r].delivered;
    }
    // Regions that do not tile the frame: what none covers is transparent. (composite()'s
    // regions always tile it; delivered pixels would be lost to this clear.)
    if (covered != frame.area()) {
        KDSWAP_CHECK(!anyDelivered);
        clearAround(image, frame, parts[root].region);
    }
    // Receives first, straight into place; then the clears, which touch other pixels.
    Requests receiving;
    std::vector<std::vector<std::uint16_t>> halves(comm.size());  // by sender, when half
    for (int r = 0; r < comm.size(); ++r) {
        const Rect& s = parts[r].sent;
        if (r == root || parts[r].delivered || s.empty()) continue;
        const std::size_t start = static_cast<std::size_t>(s.y0) * w + s.x0;
        if (halfFrom(r)) {
            halves[r].resize(4 * static_cast<std::size_t>(s.area()));
            comm.irecv(halves[r].data(), halves[r].size() * sizeof(std::uint16_t), r, kTagColour,
                       receiving);
        } else {
            comm.irecvRows(image.color.data() + start * bpp, s.height(), s.width() * bpp, w * bpp,
                           r, kTagColour, receiving);
        }
        if (withDepth)
            comm.irecvRows(image.depth.data() + start, s.height(), s.width() * 4, w * 4, r,
                           kTagDepth, receiving);
    }
    const char go = 1;
    for (int r = 0; r < comm.size(); ++r)
        if (r != root && !parts[r].delivered && !parts[r].sent.empty())
            comm.isend(&go, 1, r, kTagGo, receiving);
    for (int r = 0; r < comm.size(); ++r)
        if (!parts[r].region.empty()) clearAround(image, parts[r].region, parts[r].sent);
    receiving.wait(Partners::Present);  // every sender's parts came: its sends are posted
    for (int r = 0; r < comm.size(); ++r) {
        if (halves[r].empty()) continue;
        const Rect& s = parts[r].sent;
        const std::size_t rowValues = 4 * static_cast<std::size_t>(s.width());
        for (int y = 0; y < s.height(); ++y)
            halvesToFloats(halves[r].data() + y * rowValues,
                           reinterpret_cast<float*>(image.color.data()) +
                               4 * (static_cast<std::size_t>(s.y0 + y) * w + s.x0),
                           rowValues);
    }
    image.active = frame;
}

Frame gatherBench(const Communicator& comm, int root, const Rect& region, Frame image) {
    gatherInPlace(comm, root, {region, false}, image);
    return comm.rank() == root ? std::move(image) : Frame{};
}

}  // namespace kdswap::comp
