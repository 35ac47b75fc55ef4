// One round of the schedule: what leaves, the headers both ways, then the pixels composed in
// place or sent and received by band and blended as they arrive (see engine.h).
#include <algorithm>

#include "compositor/engine.h"
#include "compositor/frame_clear.h"
#include "compositor/shared_frames.h"
#include "src/clock.h"
#include "src/log.h"

namespace kdswap::comp::detail {
namespace {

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

}  // namespace

bool Engine::runRound(const Round& round, int roundIndex, bool deliver) {
    const Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const Rect keptActive = active_.intersect(round.parts[round.mine]);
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

    describeSends(round, encoded);
    const Rect grown = exchangeHeaders(round, roundIndex, keptActive);
    if (direct) {
        composeInPlace(round, keptActive, grown, deliver);
        ++st_->roundsInPlace;
    } else {
        exchangeAndBlend(round, roundIndex, encoded, keptActive, grown);
    }
    st_->bytesSentPerRound.push_back(st_->bytesSent - sentBefore);
    st_->roundLog.push_back({roundIndex, direct, secondsSince(roundStart)});
    active_ = grown;
    return direct && deliver;
}

void Engine::describeSends(const Round& round, bool encoded) {
    const Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const bool withDepth = !im.depth.empty();
    const std::size_t zBytes = withDepth ? sizeof(float) : 0;
    headersOut_.assign(k, Header{});
    headersIn_.assign(k, Header{});
    if (static_cast<int>(sendBufs_.size()) < k) sendBufs_.resize(k), recvBufs_.resize(k);
    // This rank's active pixels of each other member's part.
    for (int j = 0; j < k; ++j) {
        if (j == round.mine) continue;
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
}

Rect Engine::exchangeHeaders(const Round& round, int roundIndex, const Rect& keptActive) {
    const Communicator& comm = *comm_;
    const Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const SharedFrames* shared = options_.shared;
    // In place, a header also says "my frame is written up to this round": the sync before
    // sending publishes the stores, the one after receiving orders the loads that follow.
    if (shared) shared->sync();
    {
        Requests headers;
        for (int j = 0; j < k; ++j) {
            if (j == round.mine) continue;
            const int tag = tagOf(roundIndex, kHeaderTag);
            comm.irecv(&headersIn_[j], sizeof(Header), round.members[j], tag, headers);
            comm.isend(&headersOut_[j], sizeof(Header), round.members[j], tag, headers);
        }
        headers.wait();
    }
    if (shared) shared->sync();
    const Rect kept = round.parts[round.mine];
    Rect grown = keptActive;
    for (int j = 0; j < k; ++j) {
        if (j == round.mine) continue;
        const Header& h = headersIn_[j];
        KDSWAP_CHECK_EQ(h.width, im.width);
        KDSWAP_CHECK_EQ(h.height, im.height);
        KDSWAP_CHECK_EQ(h.format, static_cast<int>(im.format));
        KDSWAP_CHECK_EQ(h.withDepth, im.depth.empty() ? 0 : 1);
        KDSWAP_CHECK_EQ(h.op, static_cast<int>(options_.op));
        KDSWAP_CHECK_EQ(h.orderHash, orderHash_);
        const Rect r = h.rect();
        KDSWAP_CHECK(r.empty() || r.intersect(kept) == r);
        grown = grown.unite(r);
    }
    return grown;
}

void Engine::composeInPlace(const Round& round, const Rect& keptActive, const Rect& grown,
                            bool deliver) {
    // Compose the kept strip from the members' frames, front first; into the root's frame when
    // delivering (its pixels here were read by whoever took them over, before the chain of
    // headers that led to this round).
    const SharedFrames* shared = options_.shared;
    const int k = static_cast<int>(round.members.size());
    std::vector<Source> chain(k);
    for (int j = 0; j < k; ++j) {
        const int m = toWindow_[round.members[j]];
        chain[j] = {shared->colourOf(m), shared->depthOf(m),
                    j == round.mine ? keptActive : headersIn_[j].rect()};
        if (j != round.mine) {
            st_->bytesReceived += headersIn_[j].payload;
            st_->bytesSent += headersOut_[j].payload;
        }
    }
    const int target = deliver ? options_.deliverTo : toWindow_[comm_->rank()];
    const auto t = Clock::now();
    composeRows(chain, grown, shared->colourOf(target), shared->depthOf(target));
    st_->blendSeconds += secondsSince(t);
}

int Engine::postReceives(const Round& round, int roundIndex, bool encoded, Requests& recvs) {
    // Raw pixels travel in bands of the receiver's kept strip (the same rows for every
    // member), so that a band is blended while the next ones are still on the wire; encoded
    // messages travel whole.
    const Communicator& comm = *comm_;
    const int k = static_cast<int>(round.members.size());
    const Rect kept = round.parts[round.mine];
    const std::size_t zBytes = image_->depth.empty() ? 0 : sizeof(float);
    const int bands = encoded ? 1 : bandCount(kept, bpp_ + zBytes, options_.bandBytes);
    recvOwner_.clear();
    pending_.assign(static_cast<std::size_t>(k) * bands, 0);  // [band·k + member]
    for (int j = 0; j < k; ++j) {
        if (j == round.mine) continue;
        const Header& h = headersIn_[j];
        const Rect r = h.rect();
        if (r.empty() || h.payload == 0) continue;
        std::vector<std::uint8_t>& buf = recvBufs_[j];
        if (buf.size() < static_cast<std::size_t>(h.payload)) buf.resize(h.payload);
        auto post = [&](void* data, std::size_t bytes, int kind, int band) {
            const std::size_t before = recvs.size();
            comm.irecv(data, bytes, round.members[j], tagOf(roundIndex, kind), recvs);
            if (recvs.size() == before) return;
            recvOwner_.emplace_back(j, band);
            ++pending_[static_cast<std::size_t>(band) * k + j];
        };
        if (h.encoding == kRaw) {
            // Packed rows: colours, then depths; band b is rows rb.y0 − r.y0 … of each.
            const std::size_t colourBytes = r.area() * bpp_;
            for (int band = 0; band < bands; ++band) {
                const Rect rb = r.intersect(bandOf(kept, band, bands));
                if (rb.empty()) continue;
                const std::size_t row0 = static_cast<std::size_t>(rb.y0 - r.y0) * r.width();
                post(buf.data() + row0 * bpp_, rb.area() * bpp_, kColourTag, band);
                if (zBytes)
                    post(buf.data() + colourBytes + row0 * zBytes, rb.area() * zBytes, kDepthTag,
                         band);
            }
        } else {
            post(buf.data(), h.payload, kEncodedTag, 0);
        }
        st_->bytesReceived += h.payload;
    }
    return bands;
}

void Engine::postSends(const Round& round, int roundIndex, Requests& sends) {
    const Communicator& comm = *comm_;
    const Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const std::size_t zBytes = im.depth.empty() ? 0 : sizeof(float);
    for (int j = 0; j < k; ++j) {
        if (j == round.mine) continue;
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
                if (zBytes)
                    comm.isendRows(im.depth.data() + start, sb.height(), sb.width() * zBytes,
                                   im.width * zBytes, dest, tagOf(roundIndex, kDepthTag), sends);
            }
        } else {
            comm.isend(sendBufs_[j].data(), h.payload, dest, tagOf(roundIndex, kEncodedTag), sends);
        }
        st_->bytesSent += h.payload;
    }
}

void Engine::exchangeAndBlend(const Round& round, int roundIndex, bool encoded,
                              const Rect& keptActive, const Rect& grown) {
    Frame& im = *image_;
    const int k = static_cast<int>(round.members.size());
    const int d = round.mine;
    const Rect kept = round.parts[d];
    const bool withDepth = !im.depth.empty();
    // Post every receive, then every send.
    Requests recvs, sends;
    const int bands = postReceives(round, roundIndex, encoded, recvs);
    postSends(round, roundIndex, sends);

    // Pixels new to the active rectangle start transparent (only the kept part is touched: the
    // sends still read the others). Then blend as bands arrive, in chain order per band.
    clearAround(im, grown, keptActive.intersect(grown));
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
        const int* p = pending_.data() + static_cast<std::size_t>(band) * k;
        while (nextFront[band] >= 0 && p[nextFront[band]] == 0)
            blendBand(nextFront[band]--, band, true);
        while (nextBack[band] < k && p[nextBack[band]] == 0)
            blendBand(nextBack[band]++, band, false);
    };
    for (int band = 0; band < bands; ++band) advance(band);
    for (std::size_t done = 0; done < recvOwner_.size(); ++done) {
        // The partners' headers came: they are at their ends, so the wait never sleeps.
        const int index = recvs.waitAny(Partners::Present);
        KDSWAP_CHECK(index >= 0);
        const auto [j, band] = recvOwner_[static_cast<std::size_t>(index)];
        --pending_[static_cast<std::size_t>(band) * k + j];
        advance(band);
    }
    for (int band = 0; band < bands; ++band)
        KDSWAP_CHECK(nextFront[band] < 0 && nextBack[band] >= k);
    sends.wait(Partners::Present);
}

}  // namespace kdswap::comp::detail
