// The benchmark's compositing engine (contract in compositor/strategies.h). One schedule of
// rounds serves every strategy: a fold round (the member behind hands its pixels to the one in
// front and drops out) and group rounds of k members (the common region split across its
// rows into k strips of whole rows, strip j kept by the member j-th in visibility order). Each
// round: encode what leaves (optional), swap small headers, post every receive, send (raw rows go
// straight from the frame buffer, in up to 4 bands of rows), then blend each band into the kept
// strip as it arrives:
// members in front compose as acc ← m ∘ acc in order d−1 … 0, members behind as
// acc ← acc ∘ m in order d+1 … k−1, where ∘ is options.op (compositor/blend_op.h: over, max,
// min, sum). Every op is associative, so the two chains interleave freely and the result is
// m0 ∘ m1 ∘ … ∘ m(k−1); transparent black, the clear of pixels new to an active rectangle, is
// the empty pixel of every op.
// A round whose members share a node's window (compositor/shared_frames.h) sends headers only
// and composes the kept strip in one pass from the members' frames where they lie
// (composeRows); its last round may write into the root's frame instead of its own.
#include "compositor/strategies.h"

#include <lz4.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "compositor/frame_clear.h"
#include "compositor/frame_convert.h"
#include "compositor/pixel_kernels.h"
#include "src/log.h"

namespace kdswap::comp {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// Tags: four per round from 8000; the gather uses 8900 and 8901.
constexpr int kTagBase = 8000;
int tagOf(int round, int kind) { return kTagBase + 4 * round + kind; }
enum TagKind { kHeaderTag = 0, kColourTag = 1, kDepthTag = 2, kEncodedTag = 3 };

// kLz4 and kHalf are flags on top of kRaw/kRle (kHalf: rgba32f colours travel as halves).
enum Encoding : int { kRaw = 0, kRle = 1, kLz4 = 2, kHalf = 4 };

struct Header {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width = 0, height = 0, format = 0, withDepth = 0;
    int op = 0;  // BlendOp: every rank must blend alike
    std::uint32_t orderHash = 0;
    int encoding = kRaw;
    long long payload = 0;   // bytes on the wire (encoded messages)
    long long rawBytes = 0;  // lz4: bytes after decompression
    Rect rect() const { return {x0, y0, x1, y1}; }
};

struct Round {
    std::vector<int> members;  // comm ranks in visibility order
    std::vector<Rect> parts;   // kept part of each member
    int mine = 0;              // this rank's index in members
};

std::uint32_t hashOrder(const std::vector<int>& order, int strategy) {
    std::uint32_t h = 2166136261u;
    auto mix = [&h](int v) {
        h ^= static_cast<std::uint32_t>(v);
        h *= 16777619u;
    };
    for (int v : order) mix(v);
    mix(strategy);
    return h;
}

// k strips of whole rows while the region has at least k rows, so that every piece of a
// full-width region is one contiguous block of memory (a strided piece costs MPI a pack and an
// unpack: about 1 GB/s here against 5–10 GB/s contiguous); columns only for a region shorter
// than k rows. Strip i = [lo + i·n/k, lo + (i+1)·n/k).
std::vector<Rect> splitInto(const Rect& r, int k) {
    std::vector<Rect> parts(k);
    const bool alongX = r.height() < k;
    const int n = alongX ? r.width() : r.height();
    for (int i = 0; i < k; ++i) {
        const int a = static_cast<int>(static_cast<long long>(n) * i / k);
        const int b = static_cast<int>(static_cast<long long>(n) * (i + 1) / k);
        parts[i] =
            alongX ? Rect{r.x0 + a, r.y0, r.x0 + b, r.y1} : Rect{r.x0, r.y0 + a, r.x1, r.y0 + b};
    }
    return parts;
}

// Band b of `bands` of a kept strip: rows [y0 + b·n/bands, y0 + (b+1)·n/bands), full width.
Rect bandOf(const Rect& part, int b, int bands) {
    const int n = part.height();
    const int a = static_cast<int>(static_cast<long long>(n) * b / bands);
    const int e = static_cast<int>(static_cast<long long>(n) * (b + 1) / bands);
    return {part.x0, part.y0 + a, part.x1, part.y0 + e};
}

// How many bands raw pixels for a member keeping `part` travel in: up to 4, none under
// `minBytes` of the strip (a band's own latency must stay small against its transfer). Both
// sides compute it from the same strip.
int bandCount(const Rect& part, std::size_t pixelBytes, long long minBytes) {
    constexpr long long kMaxBands = 4;
    const long long bytes = static_cast<long long>(part.area()) * pixelBytes;
    const long long byRows = std::max(1, part.height());
    return static_cast<int>(
        std::clamp(bytes / std::max(1LL, minBytes), 1LL, std::min(kMaxBands, byRows)));
}

bool transparent(const std::uint8_t* c, std::size_t bpp, const float* z) {
    if (z && *z != kNoDepth) return false;
    for (std::size_t i = 0; i < bpp; ++i)
        if (c[i]) return false;
    return true;
}

// One input of a round read in place: a frame of the image's layout and the rectangle of it
// that counts (elsewhere transparent).
struct Source {
    const std::uint8_t* colour = nullptr;
    const float* depth = nullptr;
    Rect rect;
};

// The per-thread engine: buffers reused across frames.
class Engine {
  public:
    CompositeResult run(const Communicator& comm, Frame& image, const std::vector<int>& order,
                        const std::vector<std::pair<int, int>>& foldPairs,
                        const CompositeOptions& options, CompositeStats& st);

  private:
    // Returns whether the result went into options_.deliverTo's frame (`deliver` asks for it).
    bool runRound(const Round& round, int roundIndex, bool deliver);
    void composeRows(const std::vector<Source>& chain, const Rect& grown, std::uint8_t* outColour,
                     float* outDepth);
    std::size_t encode(const Rect& rect, std::vector<std::uint8_t>& out);
    void blendPacked(const std::uint8_t* colour, const float* depth, const Rect& rect, bool inFront,
                     bool half = false);
    void blendRle(const std::uint8_t* data, std::size_t bytes, const Rect& rect, bool inFront,
                  bool half);
    void blendMessage(int j, bool inFront);
    void blendSpan(const std::uint8_t* colour, const float* depth, int x, int y, int n,
                   bool inFront);
    // Colours as they travel: copied, or rgba32f rounded to halves (wireHalf_). Returns the
    // bytes written.
    std::size_t putColours(std::uint8_t* out, const std::uint8_t* colour, std::size_t n) const;
    // The frame's colours for n travelled ones: `colour` itself, or its halves widened.
    const std::uint8_t* wideColours(const std::uint8_t* colour, std::size_t n, bool half);

    const Communicator* comm_ = nullptr;
    Frame* image_ = nullptr;
    std::vector<int> cuts_, covering_;  // composeRows, per row
    std::vector<int> toWindow_;         // comm rank → rank of options_.shared's window
    CompositeOptions options_;
    CompositeStats* st_ = nullptr;
    std::uint32_t orderHash_ = 0;
    std::size_t bpp_ = 0;
    Rect active_;
    std::size_t lastRawBytes_ = 0;  // what encode() produced before lz4
    bool wireHalf_ = false;         // this round's messages carry half colours

    std::vector<Header> headersOut_, headersIn_;
    std::vector<std::vector<std::uint8_t>> sendBufs_, recvBufs_;
    std::vector<std::uint8_t> packBuf_, decodeBuf_;
    std::vector<float> widened_;
};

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

bool Engine::runRound(const Round& round, int roundIndex, bool deliver) {
    const Communicator& comm = *comm_;
    Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const int d = round.mine;
    const bool withDepth = !im.depth.empty();
    const std::size_t zBytes = withDepth ? sizeof(float) : 0;
    const Rect kept = round.parts[d];
    const Rect keptActive = active_.intersect(kept);
    const bool messageEncoding = options_.rle || options_.lz4;
    const SharedFrames* shared = options_.shared;
    // In place when every member shares this node's window and nothing is encoded.
    bool direct = shared && !messageEncoding;
    for (int j = 0; j < k && direct; ++j) direct = shared->local(toWindow_[round.members[j]]);
    // Half colours in the messages of a round that does not read in place.
    wireHalf_ = options_.halfMessages && im.format == PixelFormat::Rgba32f && !direct;
    const bool encoded = messageEncoding || wireHalf_;
    ++st_->rounds;
    const long long sentBefore = st_->bytesSent;
    const auto roundStart = Clock::now();

    headersOut_.assign(k, Header{});
    headersIn_.assign(k, Header{});
    if (static_cast<int>(sendBufs_.size()) < k) sendBufs_.resize(k), recvBufs_.resize(k);

    // 1. What leaves: this rank's active pixels of each other member's part.
    for (int j = 0; j < k; ++j) {
        if (j == d) continue;
        const Rect r = active_.intersect(round.parts[j]);
        Header& h = headersOut_[j];
        if (!r.empty()) h.x0 = r.x0, h.y0 = r.y0, h.x1 = r.x1, h.y1 = r.y1;
        h.width = im.width, h.height = im.height;
        h.format = static_cast<int>(im.format), h.withDepth = withDepth;
        h.op = static_cast<int>(options_.op);
        h.orderHash = orderHash_;
        if (encoded && !r.empty()) {
            const auto t = Clock::now();
            h.encoding =
                (options_.rle ? kRle : kRaw) | (options_.lz4 ? kLz4 : 0) | (wireHalf_ ? kHalf : 0);
            h.payload = static_cast<long long>(encode(r, sendBufs_[j]));
            h.rawBytes = static_cast<long long>(lastRawBytes_);  // before lz4
            st_->encodeSeconds += secondsSince(t);
        } else {
            h.payload = r.area() * static_cast<long long>(bpp_ + zBytes);
        }
    }
    // 2. Headers both ways. In place, a header also says "my frame is written up to this
    // round": the sync before sending publishes the stores, the one after receiving orders the
    // loads that follow.
    if (shared) shared->sync();
    {
        std::vector<MPI_Request> reqs;
        reqs.reserve(2 * k);
        for (int j = 0; j < k; ++j) {
            if (j == d) continue;
            MPI_Request r;
            KDSWAP_MPI(MPI_Irecv(&headersIn_[j], sizeof(Header), MPI_BYTE, round.members[j],
                                 tagOf(roundIndex, kHeaderTag), comm.handle(), &r));
            reqs.push_back(r);
            KDSWAP_MPI(MPI_Isend(&headersOut_[j], sizeof(Header), MPI_BYTE, round.members[j],
                                 tagOf(roundIndex, kHeaderTag), comm.handle(), &r));
            reqs.push_back(r);
        }
        waitAllQuietly(static_cast<int>(reqs.size()), reqs.data());
    }
    if (shared) shared->sync();
    Rect grown = keptActive;
    for (int j = 0; j < k; ++j) {
        if (j == d) continue;
        const Header& h = headersIn_[j];
        KDSWAP_CHECK_EQ(h.width, im.width);
        KDSWAP_CHECK_EQ(h.height, im.height);
        KDSWAP_CHECK_EQ(h.format, static_cast<int>(im.format));
        KDSWAP_CHECK_EQ(h.withDepth, withDepth ? 1 : 0);
        KDSWAP_CHECK_EQ(h.op, static_cast<int>(options_.op));
        KDSWAP_CHECK_EQ(h.orderHash, orderHash_);
        const Rect r = h.rect();
        KDSWAP_CHECK(r.empty() || r.intersect(kept) == r);
        grown = grown.unite(r);
    }

    if (direct) {
        // 3'. Compose the kept strip from the members' frames, front first; into the root's
        // frame when delivering (its pixels here were read by whoever took them over, before
        // the chain of headers that led to this round).
        std::vector<Source> chain(k);
        for (int j = 0; j < k; ++j) {
            const int m = toWindow_[round.members[j]];
            chain[j] = {shared->colourOf(m), shared->depthOf(m),
                        j == d ? keptActive : headersIn_[j].rect()};
            if (j != d) {
                st_->bytesReceived += headersIn_[j].payload;
                st_->bytesSent += headersOut_[j].payload;
            }
        }
        ++st_->roundsInPlace;
        const int target = deliver ? options_.deliverTo : toWindow_[comm.rank()];
        const auto t = Clock::now();
        composeRows(chain, grown, shared->colourOf(target), shared->depthOf(target));
        st_->blendSeconds += secondsSince(t);
        st_->bytesSentPerRound.push_back(st_->bytesSent - sentBefore);
        st_->roundLog.push_back({roundIndex, true, secondsSince(roundStart)});
        active_ = grown;
        return deliver;
    }

    // 3. Post every receive, then every send. Raw pixels travel in bands of the receiver's
    // kept strip (the same rows for every member), so that a band is blended while the next
    // ones are still on the wire; encoded messages travel whole.
    const int bands = encoded ? 1 : bandCount(kept, bpp_ + zBytes, options_.bandBytes);
    std::vector<MPI_Request> recvs;
    std::vector<std::pair<int, int>> recvOwner;                        // (member, band)
    std::vector<int> pending(static_cast<std::size_t>(k) * bands, 0);  // [band·k + member]
    for (int j = 0; j < k; ++j) {
        if (j == d) continue;
        const Header& h = headersIn_[j];
        const Rect r = h.rect();
        if (r.empty() || h.payload == 0) continue;
        std::vector<std::uint8_t>& buf = recvBufs_[j];
        if (buf.size() < static_cast<std::size_t>(h.payload)) buf.resize(h.payload);
        auto post = [&](void* data, std::size_t bytes, int kind, int band) {
            MPI_Request q;
            KDSWAP_MPI(MPI_Irecv(data, static_cast<int>(bytes), MPI_BYTE, round.members[j],
                                 tagOf(roundIndex, kind), comm.handle(), &q));
            recvs.push_back(q);
            recvOwner.emplace_back(j, band);
            ++pending[static_cast<std::size_t>(band) * k + j];
        };
        if (h.encoding == kRaw) {
            // Packed rows: colours, then depths; band b is rows rb.y0 − r.y0 … of each.
            const std::size_t colourBytes = r.area() * bpp_;
            for (int band = 0; band < bands; ++band) {
                const Rect rb = r.intersect(bandOf(kept, band, bands));
                if (rb.empty()) continue;
                const std::size_t row0 = static_cast<std::size_t>(rb.y0 - r.y0) * r.width();
                post(buf.data() + row0 * bpp_, rb.area() * bpp_, kColourTag, band);
                if (withDepth)
                    post(buf.data() + colourBytes + row0 * zBytes, rb.area() * zBytes, kDepthTag,
                         band);
            }
        } else {
            post(buf.data(), h.payload, kEncodedTag, 0);
        }
        st_->bytesReceived += h.payload;
    }
    Requests sends;
    for (int j = 0; j < k; ++j) {
        if (j == d) continue;
        const Header& h = headersOut_[j];
        const Rect r = h.rect();
        if (r.empty() || h.payload == 0) continue;
        const int dest = round.members[j];
        if (h.encoding == kRaw) {
            // The bands of the receiver's strip, in order (MPI keeps same-tag order).
            const int theirBands = bandCount(round.parts[j], bpp_ + zBytes, options_.bandBytes);
            for (int band = 0; band < theirBands; ++band) {
                const Rect sb = r.intersect(bandOf(round.parts[j], band, theirBands));
                if (sb.empty()) continue;
                const std::size_t start = static_cast<std::size_t>(sb.y0) * im.width + sb.x0;
                comm.isendRows(im.color.data() + start * bpp_, sb.height(), sb.width() * bpp_,
                               im.width * bpp_, dest, tagOf(roundIndex, kColourTag), sends);
                if (withDepth)
                    comm.isendRows(im.depth.data() + start, sb.height(), sb.width() * zBytes,
                                   im.width * zBytes, dest, tagOf(roundIndex, kDepthTag), sends);
            }
        } else {
            comm.isend(sendBufs_[j].data(), h.payload, dest, tagOf(roundIndex, kEncodedTag), sends);
        }
        st_->bytesSent += h.payload;
    }

    // 4. Pixels new to the active rectangle start transparent (only the kept part is touched:
    // the sends still read the others). Then blend as bands arrive, in chain order per band.
    { clearAround(im, grown, keptActive.intersect(grown)); }
    auto blendBand = [&](int j, int band, bool inFront) {
        const Header& h = headersIn_[j];
        if (h.encoding != kRaw) {
            blendMessage(j, inFront);
            return;
        }
        const Rect r = h.rect();
        const Rect rb = r.intersect(bandOf(kept, band, bands));
        if (rb.empty() || h.payload == 0) return;
        const auto t = Clock::now();
        const std::uint8_t* data = recvBufs_[j].data();
        const std::size_t row0 = static_cast<std::size_t>(rb.y0 - r.y0) * r.width();
        const float* depth =
            withDepth ? reinterpret_cast<const float*>(data + r.area() * bpp_) + row0 : nullptr;
        blendPacked(data + row0 * bpp_, depth, rb, inFront);
        st_->blendSeconds += secondsSince(t);
    };
    std::vector<int> nextFront(bands, d - 1), nextBack(bands, d + 1);
    auto advance = [&](int band) {
        const int* p = pending.data() + static_cast<std::size_t>(band) * k;
        while (nextFront[band] >= 0 && p[nextFront[band]] == 0)
            blendBand(nextFront[band]--, band, true);
        while (nextBack[band] < k && p[nextBack[band]] == 0)
            blendBand(nextBack[band]++, band, false);
    };
    for (int band = 0; band < bands; ++band) advance(band);
    for (std::size_t done = 0; done < recvs.size(); ++done) {
        // The partners' headers came: they are at their ends, so the wait never sleeps.
        const int index =
            waitAnyQuietly(static_cast<int>(recvs.size()), recvs.data(), Partners::Present);
        KDSWAP_CHECK(index != MPI_UNDEFINED);
        const auto [j, band] = recvOwner[index];
        --pending[static_cast<std::size_t>(band) * k + j];
        advance(band);
    }
    for (int band = 0; band < bands; ++band)
        KDSWAP_CHECK(nextFront[band] < 0 && nextBack[band] >= k);
    sends.wait(Partners::Present);
    st_->bytesSentPerRound.push_back(st_->bytesSent - sentBefore);
    st_->roundLog.push_back({roundIndex, false, secondsSince(roundStart)});
    active_ = grown;
    return false;
}

CompositeResult Engine::run(const Communicator& comm, Frame& image, const std::vector<int>& order,
                            const std::vector<std::pair<int, int>>& foldPairs,
                            const CompositeOptions& options, CompositeStats& st) {
    const auto start = Clock::now();
    comm_ = &comm, image_ = &image, options_ = options, st_ = &st;
    bpp_ = bytesPerPixel(image.format);
    const int size = comm.size(), me = comm.rank();
    const Rect frame{0, 0, image.width, image.height};
    KDSWAP_CHECK_EQ(image.color.size(), frame.area() * bpp_);
    KDSWAP_CHECK(image.depth.empty() ||
                 image.depth.size() == static_cast<std::size_t>(frame.area()));
    KDSWAP_CHECK(options.radixK >= 2);
    toWindow_.clear();
    if (options.shared) {
        KDSWAP_CHECK(options.shared->holds(image));
        KDSWAP_CHECK(options.deliverTo >= -1 && options.deliverTo < options.shared->size());
        toWindow_ = options.shared->windowRanks(comm);
    }

    KDSWAP_CHECK_EQ(static_cast<int>(order.size()), size);
    std::vector<int> position(size, -1);
    for (int i = 0; i < size; ++i) {
        KDSWAP_CHECK(order[i] >= 0 && order[i] < size);
        KDSWAP_CHECK_EQ(position[order[i]], -1);
        position[order[i]] = i;
    }
    orderHash_ = hashOrder(order, static_cast<int>(options.strategy));
    active_ = image.active.intersect(frame);
    if (!options.activeRects) {
        clearOutsideActive(image);
        active_ = frame;
    }

    int folds = 0;
    const std::vector<int> factors = roundFactors(options, size, &folds);
    std::vector<int> foldPartner(size, -1);
    auto link = [&](int a, int b) {
        KDSWAP_CHECK(a >= 0 && a < size && b >= 0 && b < size);
        KDSWAP_CHECK(foldPartner[a] == -1 && foldPartner[b] == -1);
        KDSWAP_CHECK_EQ(std::abs(position[a] - position[b]), 1);
        foldPartner[a] = b, foldPartner[b] = a;
    };
    if (options.strategy == Strategy::BinarySwap && !foldPairs.empty()) {
        KDSWAP_CHECK_EQ(static_cast<int>(foldPairs.size()), folds);
        for (const auto& [a, b] : foldPairs) link(a, b);
    } else {
        for (int f = 0; f < folds; ++f) link(order[2 * f], order[2 * f + 1]);
    }
    std::vector<int> survivor;
    for (int i = 0; i < size; ++i) {
        survivor.push_back(order[i]);
        if (foldPartner[order[i]] >= 0) ++i;
    }

    int roundIndex = 0;
    if (const int partner = foldPartner[me]; partner >= 0) {
        Round fold;
        const bool front = position[me] < position[partner];
        fold.members = front ? std::vector<int>{me, partner} : std::vector<int>{partner, me};
        fold.parts = {frame, Rect{}};  // by member: the front one keeps the frame
        fold.mine = front ? 0 : 1;
        runRound(fold, roundIndex, false);
        if (!front) {
            st.totalSeconds = secondsSince(start);
            return {};
        }
    }
    ++roundIndex;

    // Mixed radix: digit r of the survivor position has weight Π_{s<r} factor_s; a round's
    // group differs only in its digit, so its members hold adjacent runs of the order.
    int pos = 0;
    while (survivor[pos] != me) ++pos;
    Rect region = frame;
    int stride = 1;
    bool delivered = false;
    const bool deliver = options.shared && options.deliverTo >= 0 &&
                         options.deliverTo != toWindow_[me] &&
                         options.shared->local(options.deliverTo);
    for (std::size_t f = 0; f < factors.size(); ++f) {
        const int k = factors[f];
        const int digit = (pos / stride) % k;
        const int base = pos - digit * stride;
        Round round;
        for (int j = 0; j < k; ++j) round.members.push_back(survivor[base + j * stride]);
        round.parts = splitInto(region, k);
        round.mine = digit;
        delivered = runRound(round, roundIndex++, deliver && f + 1 == factors.size());
        region = round.parts[digit];
        stride *= k;
    }

    // What the gather needs to move: the rest of the region is transparent, and not written.
    image.active = active_.intersect(region);
    if (options.shared) options.shared->sync();
    st.totalSeconds = secondsSince(start);
    return {region, delivered && !region.empty()};
}

}  // namespace

const char* strategyName(Strategy s) {
    switch (s) {
        case Strategy::BinarySwap:
            return "binary-swap";
        case Strategy::BinarySwap23:
            return "binary-swap-23";
        case Strategy::RadixK:
            return "radix-k";
        case Strategy::DirectSend:
            return "direct-send";
    }
    return "?";
}

std::vector<int> roundFactors(const CompositeOptions& options, int count, int* folded) {
    std::vector<int> factors;
    int f = 0;
    switch (options.strategy) {
        case Strategy::BinarySwap: {
            int p = 1;
            while (p * 2 <= count) p *= 2, factors.push_back(2);
            f = count - p;
            break;
        }
        case Strategy::BinarySwap23: {
            // The largest 2^a·3^b ≤ count.
            int best = 1, bestA = 0, bestB = 0;
            for (int b = 0, p3 = 1; p3 <= count; ++b, p3 *= 3)
                for (int a = 0, p = p3; p <= count; ++a, p *= 2)
                    if (p > best) best = p, bestA = a, bestB = b;
            factors.assign(bestA, 2);
            factors.insert(factors.end(), bestB, 3);
            f = count - best;
            break;
        }
        case Strategy::RadixK: {
            int n = count;
            while (n > 1) {
                int pick = 0;
                for (int d = std::min(n, options.radixK); d >= 2 && !pick; --d)
                    if (n % d == 0) pick = d;
                if (!pick)
                    for (int d = 2; d <= n && !pick; ++d)
                        if (n % d == 0) pick = d;
                factors.push_back(pick);
                n /= pick;
            }
            break;
        }
        case Strategy::DirectSend:
            if (count > 1) factors.push_back(count);
            break;
    }
    if (folded) *folded = f;
    return factors;
}

CompositeResult composite(const Communicator& comm, Frame& image, const std::vector<int>& order,
                          const std::vector<std::pair<int, int>>& foldPairs,
                          const CompositeOptions& options, CompositeStats* stats) {
    thread_local Engine engine;
    CompositeStats unused;
    CompositeStats& st = stats ? *stats : unused;
    st = {};
    return engine.run(comm, image, order, foldPairs, options, st);
}

}  // namespace kdswap::comp
