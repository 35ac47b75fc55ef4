// Gathering the composited pieces onto one rank (the host, or rank 0 of a single-process run).
#include <algorithm>

#include "compositor/blend.h"
#include "compositor/compositor.h"
#include "src/log.h"

namespace kdswap::comp {
namespace {
constexpr int kTagRgba = 7900;
constexpr int kTagDepth = 7901;
}  // namespace

Image gatherPieces(const Communicator& comm, int root, const Piece& piece, int width, int height,
                   bool withDepth) {
    const Rect frame{0, 0, width, height};
    const Rect region = piece.region.empty() ? Rect{} : piece.region;
    if (!region.empty()) {
        KDSWAP_CHECK(region.intersect(frame) == region);
        KDSWAP_CHECK_EQ(piece.image.width(), width);
        KDSWAP_CHECK_EQ(piece.image.height(), height);
        KDSWAP_CHECK(!withDepth || piece.image.hasDepth());
    }

    // Everyone's region, on root.
    std::vector<Rect> regions(comm.rank() == root ? comm.size() : 0);
    comm.gather(&region, sizeof region, regions.data(), root);

    if (comm.rank() != root) {
        if (region.empty()) return {};
        Requests sending;
        const std::size_t start = static_cast<std::size_t>(region.y0) * width + region.x0;
        comm.isendRows(piece.image.rgba() + start, region.height(),
                       region.width() * sizeof(glm::vec4), width * sizeof(glm::vec4), root,
                       kTagRgba, sending);
        if (withDepth)
            comm.isendRows(piece.image.depth() + start, region.height(),
                           region.width() * sizeof(float), width * sizeof(float), root, kTagDepth,
                           sending);
        sending.wait();
        return {};
    }

    // Root: regions must tile part of the frame without overlap, since the receives write
    // straight into the frame.
    for (int r = 0; r < comm.size(); ++r) {
        const Rect& a = regions[r];
        if (a.empty()) continue;
        KDSWAP_CHECK(a.intersect(frame) == a);
        for (int s = r + 1; s < comm.size(); ++s) KDSWAP_CHECK(a.intersect(regions[s]).empty());
    }

    Image out(width, height, withDepth);
    Requests receiving;
    for (int r = 0; r < comm.size(); ++r) {
        const Rect& a = regions[r];
        if (a.empty() || r == root) continue;
        const std::size_t start = static_cast<std::size_t>(a.y0) * width + a.x0;
        comm.irecvRows(out.rgba() + start, a.height(), a.width() * sizeof(glm::vec4),
                       width * sizeof(glm::vec4), r, kTagRgba, receiving);
        if (withDepth)
            comm.irecvRows(out.depth() + start, a.height(), a.width() * sizeof(float),
                           width * sizeof(float), r, kTagDepth, receiving);
    }
    // Root's own piece, row by row, while the others arrive.
    for (int y = region.y0; y < region.y1; ++y) {
        const std::size_t start = static_cast<std::size_t>(y) * width + region.x0;
        std::copy_n(piece.image.rgba() + start, region.width(), out.rgba() + start);
        if (withDepth)
            std::copy_n(piece.image.depth() + start, region.width(), out.depth() + start);
    }
    receiving.wait();
    return out;
}

}  // namespace kdswap::comp
