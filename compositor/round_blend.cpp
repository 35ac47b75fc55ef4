// A round's pixels: what leaves encoded (RLE, lz4, half colours) and what arrives blended into
// the kept strip, by message or composed in place from the members' frames (see engine.h).
#include <lz4.h>

#include <algorithm>
#include <cstring>

#include "compositor/engine.h"
#include "compositor/frame_convert.h"
#include "compositor/pixel_kernels.h"
#include "src/clock.h"
#include "src/log.h"

namespace kdswap::comp::detail {
namespace {

bool transparent(const std::uint8_t* c, std::size_t bpp, const float* z) {
    if (z && *z != kNoDepth) return false;
    for (std::size_t i = 0; i < bpp; ++i)
        if (c[i]) return false;
    return true;
}

}  // namespace

std::size_t Engine::putColours(std::uint8_t* out, const std::uint8_t* colour, std::size_t n) const {
    if (!wireHalf_) {
        std::memcpy(out, colour, n * bpp_);
        return n * bpp_;
    }
    floatsToHalves(reinterpret_cast<const float*>(colour), reinterpret_cast<std::uint16_t*>(out),
                   4 * n);
    return n * 4 * sizeof(std::uint16_t);
}

const std::uint8_t* Engine::wideColours(const std::uint8_t* colour, std::size_t n, bool half) {
    if (!half) return colour;
    if (widened_.size() < 4 * n) widened_.resize(4 * n);
    halvesToFloats(reinterpret_cast<const std::uint16_t*>(colour), widened_.data(), 4 * n);
    return reinterpret_cast<const std::uint8_t*>(widened_.data());
}

std::size_t Engine::encode(const Rect& rect, std::vector<std::uint8_t>& out) {
    const Frame& im = *image_;
    const bool withDepth = !im.depth.empty();
    const std::size_t bpp = bpp_;
    const std::size_t zBytes = withDepth ? sizeof(float) : 0;
    const std::size_t area = static_cast<std::size_t>(rect.area());
    std::vector<std::uint8_t>& raw = options_.lz4 ? packBuf_ : out;
    std::size_t used = 0;
    if (options_.rle) {
        // Records: u32 skip, u32 count, count colours, count depths. Active runs stay within
        // a row; a skip may span rows. Worst case: one record per active pixel.
        const std::size_t capacity = area * (bpp + zBytes + 8) + 8;
        if (raw.size() < capacity) raw.resize(capacity);
        std::uint8_t* p = raw.data();
        std::uint32_t skip = 0;
        for (int y = rect.y0; y < rect.y1; ++y) {
            const std::size_t rowStart = static_cast<std::size_t>(y) * im.width;
            int x = rect.x0;
            while (x < rect.x1) {
                const std::uint8_t* c = im.color.data() + (rowStart + x) * bpp;
                const float* z = withDepth ? im.depth.data() + rowStart + x : nullptr;
                if (transparent(c, bpp, z)) {
                    ++skip, ++x;
                    continue;
                }
                int end = x + 1;
                while (end < rect.x1 &&
                       !transparent(im.color.data() + (rowStart + end) * bpp, bpp,
                                    withDepth ? im.depth.data() + rowStart + end : nullptr))
                    ++end;
                const std::uint32_t count = static_cast<std::uint32_t>(end - x);
                std::memcpy(p, &skip, 4);
                std::memcpy(p + 4, &count, 4);
                p += 8;
                p += putColours(p, c, count);
                if (withDepth) {
                    std::memcpy(p, z, count * zBytes);
                    p += count * zBytes;
                }
                skip = 0;
                x = end;
            }
        }
        used = static_cast<std::size_t>(p - raw.data());
    } else {
        // Packed rows: colours, then depths.
        const std::size_t capacity = area * (bpp + zBytes);
        if (raw.size() < capacity) raw.resize(capacity);
        std::uint8_t* p = raw.data();
        for (int y = rect.y0; y < rect.y1; ++y)
            p += putColours(
                p, im.color.data() + (static_cast<std::size_t>(y) * im.width + rect.x0) * bpp,
                rect.width());
        if (withDepth)
            for (int y = rect.y0; y < rect.y1; ++y, p += rect.width() * zBytes)
                std::memcpy(p, im.depth.data() + static_cast<std::size_t>(y) * im.width + rect.x0,
                            rect.width() * zBytes);
        used = static_cast<std::size_t>(p - raw.data());
    }
    lastRawBytes_ = used;
    if (!options_.lz4) return used;
    const int bound = LZ4_compressBound(static_cast<int>(used));
    if (out.size() < static_cast<std::size_t>(bound)) out.resize(bound);
    const int n =
        LZ4_compress_default(reinterpret_cast<const char*>(raw.data()),
                             reinterpret_cast<char*>(out.data()), static_cast<int>(used), bound);
    KDSWAP_CHECK(n > 0);
    return static_cast<std::size_t>(n);
}

void Engine::blendSpan(const std::uint8_t* colour, const float* depth, int x, int y, int n,
                       bool inFront) {
    Frame& im = *image_;
    const std::size_t at = static_cast<std::size_t>(y) * im.width + x;
    std::uint8_t* fc = im.color.data() + at * bpp_;
    if (inFront)
        blendRow(options_.op, im.format, colour, fc, fc, n);
    else
        blendRow(options_.op, im.format, fc, colour, fc, n);
    if (depth && !im.depth.empty())
        minDepthRow(depth, im.depth.data() + at, im.depth.data() + at, n);
}

void Engine::blendPacked(const std::uint8_t* colour, const float* depth, const Rect& rect,
                         bool inFront, bool half) {
    const int w = rect.width();
    const std::size_t wire = half ? 4 * sizeof(std::uint16_t) : bpp_;
    for (int y = rect.y0; y < rect.y1; ++y) {
        const std::size_t row = static_cast<std::size_t>(y - rect.y0) * w;
        blendSpan(wideColours(colour + row * wire, w, half), depth ? depth + row : nullptr, rect.x0,
                  y, w, inFront);
    }
    st_->pixelsBlended += rect.area();
}

void Engine::blendRle(const std::uint8_t* p, std::size_t bytes, const Rect& rect, bool inFront,
                      bool half) {
    const bool withDepth = !image_->depth.empty();
    const std::size_t wire = half ? 4 * sizeof(std::uint16_t) : bpp_;
    const std::uint8_t* end = p + bytes;
    const long long w = rect.width();
    long long i = 0;
    while (p + 8 <= end) {
        std::uint32_t skip, count;
        std::memcpy(&skip, p, 4);
        std::memcpy(&count, p + 4, 4);
        p += 8;
        i += skip;
        const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
        KDSWAP_CHECK(x + static_cast<long long>(count) <= w && y < rect.height());
        KDSWAP_CHECK(p + count * wire <= end);
        const std::uint8_t* colour = wideColours(p, count, half);
        p += count * wire;
        const float* depth = nullptr;
        if (withDepth) {
            depth = reinterpret_cast<const float*>(p);  // records keep 4-byte alignment
            p += count * sizeof(float);
        }
        blendSpan(colour, depth, rect.x0 + x, rect.y0 + y, static_cast<int>(count), inFront);
        st_->pixelsBlended += count;
        i += count;
    }
    KDSWAP_CHECK(p == end);
}

void Engine::blendMessage(int j, bool inFront) {
    const Header& h = headersIn_[j];
    const Rect rect = h.rect();
    if (rect.empty() || (h.encoding != kRaw && h.payload == 0)) return;
    const std::uint8_t* data = recvBufs_[j].data();
    std::size_t bytes = static_cast<std::size_t>(h.payload);
    if (h.encoding & kLz4) {
        const auto t = Clock::now();
        if (decodeBuf_.size() < static_cast<std::size_t>(h.rawBytes)) decodeBuf_.resize(h.rawBytes);
        const int n = LZ4_decompress_safe(
            reinterpret_cast<const char*>(data), reinterpret_cast<char*>(decodeBuf_.data()),
            static_cast<int>(h.payload), static_cast<int>(h.rawBytes));
        KDSWAP_CHECK_EQ(n, static_cast<int>(h.rawBytes));
        data = decodeBuf_.data();
        bytes = static_cast<std::size_t>(n);
        st_->encodeSeconds += secondsSince(t);
    }
    const auto t = Clock::now();
    const bool half = (h.encoding & kHalf) != 0;
    if (h.encoding & kRle) {
        blendRle(data, bytes, rect, inFront, half);
    } else {
        const bool withDepth = !image_->depth.empty();
        const std::size_t wire = half ? 4 * sizeof(std::uint16_t) : bpp_;
        KDSWAP_CHECK_EQ(bytes, rect.area() * (wire + (withDepth ? sizeof(float) : 0)));
        const float* depth =
            withDepth ? reinterpret_cast<const float*>(data + rect.area() * wire) : nullptr;
        blendPacked(data, depth, rect, inFront, half);
    }
    st_->blendSeconds += secondsSince(t);
}

// out = chain[0] ∘ chain[1] ∘ … on `grown` (∘ = options_.op), one pass: each row splits at the
// sources' edges into runs covered by the same sources; a run no source covers becomes transparent,
// a run one source covers is copied (nothing to do when that source is `out` itself), and two or
// more are blended, each pixel read once from every source and written once per blend.
void Engine::composeRows(const std::vector<Source>& chain, const Rect& grown,
                         std::uint8_t* outColour, float* outDepth) {
    const Frame& im = *image_;
    const std::size_t w = static_cast<std::size_t>(im.width);
    const std::size_t bpp = bpp_;
    for (int y = grown.y0; y < grown.y1; ++y) {
        cuts_.assign({grown.x0, grown.x1});
        for (const Source& src : chain)
            if (!src.rect.empty() && y >= src.rect.y0 && y < src.rect.y1)
                cuts_.push_back(src.rect.x0), cuts_.push_back(src.rect.x1);
        std::sort(cuts_.begin(), cuts_.end());
        cuts_.erase(std::unique(cuts_.begin(), cuts_.end()), cuts_.end());
        for (std::size_t c = 0; c + 1 < cuts_.size(); ++c) {
            const int a = cuts_[c], n = cuts_[c + 1] - a;
            covering_.clear();
            for (int i = 0; i < static_cast<int>(chain.size()); ++i) {
                const Rect& r = chain[i].rect;
                if (!r.empty() && y >= r.y0 && y < r.y1 && a >= r.x0 && a < r.x1)
                    covering_.push_back(i);
            }
            const std::size_t at = static_cast<std::size_t>(y) * w + a;
            std::uint8_t* oc = outColour + at * bpp;
            float* oz = outDepth ? outDepth + at : nullptr;
            if (covering_.empty()) {
                std::memset(oc, 0, n * bpp);
                if (oz) std::fill_n(oz, n, kNoDepth);
                continue;
            }
            // `out` may be one of the sources (this rank's own frame, or the root's when the
            // root is a member): that source is consumed by the first blend, before `out` is
            // written, and the chain grows from it to both sides (every op is associative).
            const int m = static_cast<int>(covering_.size());
            int alias = 0;
            for (int i = 0; i < m; ++i)
                if (chain[covering_[i]].colour == outColour) alias = i;
            auto colourOf = [&](int i) { return chain[covering_[i]].colour + at * bpp; };
            auto depthOf = [&](int i) { return chain[covering_[i]].depth + at; };
            if (m == 1) {
                if (colourOf(0) != oc) {
                    std::memcpy(oc, colourOf(0), n * bpp);
                    if (oz) std::copy_n(depthOf(0), n, oz);
                }
                continue;
            }
            int lo = alias, hi = alias;  // sources lo..hi are composited in `out`
            if (hi + 1 < m)
                ++hi;
            else
                --lo;
            const BlendOp op = options_.op;
            blendRow(op, im.format, colourOf(lo), colourOf(hi), oc, n);
            if (oz) minDepthRow(depthOf(lo), depthOf(hi), oz, n);
            while (hi + 1 < m) {
                blendRow(op, im.format, oc, colourOf(++hi), oc, n);  // behind: out ← out ∘ c
                if (oz) minDepthRow(oz, depthOf(hi), oz, n);
            }
            while (lo > 0) {
                blendRow(op, im.format, colourOf(--lo), oc, oc, n);  // in front: out ← c ∘ out
                if (oz) minDepthRow(depthOf(lo), oz, oz, n);
            }
            st_->pixelsBlended += static_cast<long long>(n) * (m - 1);
        }
    }
}

}  // namespace kdswap::comp::detail
