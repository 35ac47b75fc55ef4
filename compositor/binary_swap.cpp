// Binary swap with a fold for non-power-of-two rank counts (the contract and the algorithm are
// described at binarySwap in compositor.h; IceT src/strategies/bswap.c is the model).
// Every exchange swaps a small header first, so only active pixels travel and each side knows
// exactly what it will receive; pixel rows go out straight from the frame buffer and come in
// packed, to be blended from there into the kept half while the send drains.
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

#include "compositor/blend.h"
#include "compositor/compositor.h"
#include "src/log.h"

namespace kdswap::comp {
namespace {

// Tags: three per stage (stage 0 = fold, stage k + 1 = swap round k), far above small tags
// other code might use on the same communicator.
constexpr int kTagBase = 7000;
int headerTag(int stage) { return kTagBase + 3 * stage; }
int rgbaTag(int stage) { return kTagBase + 3 * stage + 1; }
int depthTag(int stage) { return kTagBase + 3 * stage + 2; }

// What partners tell each other before an exchange: the rectangle that follows, and what
// both must agree on.
struct Header {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width = 0, height = 0;
    int withDepth = 0;
    std::uint32_t orderHash = 0;

    Rect rect() const { return {x0, y0, x1, y1}; }
};

Header makeHeader(const Rect& rect, const Image& image, std::uint32_t orderHash) {
    Header h;
    h.x0 = rect.x0, h.y0 = rect.y0, h.x1 = rect.x1, h.y1 = rect.y1;
    h.width = image.width();
    h.height = image.height();
    h.withDepth = image.hasDepth() ? 1 : 0;
    h.orderHash = orderHash;
    return h;
}

// The partner's header must describe the same frame and order, and a rectangle inside
// `allowed` (the half this rank keeps, or the whole frame for the fold).
void checkHeader(const Header& h, const Image& image, std::uint32_t orderHash,
                 const Rect& allowed) {
    KDSWAP_CHECK_EQ(h.width, image.width());
    KDSWAP_CHECK_EQ(h.height, image.height());
    KDSWAP_CHECK_EQ(h.withDepth, image.hasDepth() ? 1 : 0);
    KDSWAP_CHECK_EQ(h.orderHash, orderHash);
    const Rect r = h.rect();
    KDSWAP_CHECK(r.empty() || r.intersect(allowed) == r);
}

// FNV-1a over the order and the fold pairs.
std::uint32_t hashOrder(const std::vector<int>& order,
                        const std::vector<std::pair<int, int>>& foldPairs) {
    std::uint32_t h = 2166136261u;
    auto mix = [&h](int v) {
        h ^= static_cast<std::uint32_t>(v);
        h *= 16777619u;
    };
    for (int v : order) mix(v);
    for (const auto& [a, b] : foldPairs) mix(a), mix(b);
    return h;
}

// Halves `region` into top and bottom rows while it has two rows or more, so the halves of a
// full-width region are contiguous in memory (strided pieces cost MPI a pack and an unpack);
// left and right only for a single row.
std::pair<Rect, Rect> splitRows(const Rect& r) {
    if (r.height() < 2) {
        const int mid = r.x0 + r.width() / 2;
        return {{r.x0, r.y0, mid, r.y1}, {mid, r.y0, r.x1, r.y1}};
    }
    const int mid = r.y0 + r.height() / 2;
    return {{r.x0, r.y0, r.x1, mid}, {r.x0, mid, r.x1, r.y1}};
}

std::size_t bytesPerPixel(const Image& image) {
    return sizeof(glm::vec4) + (image.hasDepth() ? sizeof(float) : 0);
}

// Posts the rows of `rect` of `image` to `dest`, unpacked.
void sendRect(const Communicator& comm, const Image& image, const Rect& rect, int dest, int stage,
              Requests& requests, SwapStats& stats) {
    if (rect.empty()) return;
    const std::size_t start = static_cast<std::size_t>(rect.y0) * image.width() + rect.x0;
    comm.isendRows(image.rgba() + start, rect.height(), rect.width() * sizeof(glm::vec4),
                   image.width() * sizeof(glm::vec4), dest, rgbaTag(stage), requests);
    if (image.hasDepth())
        comm.isendRows(image.depth() + start, rect.height(), rect.width() * sizeof(float),
                       image.width() * sizeof(float), dest, depthTag(stage), requests);
    const long long bytes = rect.area() * static_cast<long long>(bytesPerPixel(image));
    stats.pixelBytesSent += bytes;
    stats.pixelBytesSentPerExchange.back() += bytes;
}

// Reused receive buffers, holding one packed rectangle.
struct Inbox {
    std::vector<glm::vec4> rgba;
    std::vector<float> depth;

    // Posts the receive of `rect` from `source`; returns its view once it is waited for.
    ConstPixelView post(const Communicator& comm, const Image& image, const Rect& rect, int source,
                        int stage, Requests& requests, SwapStats& stats) {
        const std::size_t n = static_cast<std::size_t>(rect.area());
        if (rgba.size() < n) rgba.resize(n);
        comm.irecv(rgba.data(), n * sizeof(glm::vec4), source, rgbaTag(stage), requests);
        if (image.hasDepth()) {
            if (depth.size() < n) depth.resize(n);
            comm.irecv(depth.data(), n * sizeof(float), source, depthTag(stage), requests);
        }
        stats.pixelBytesReceived += rect.area() * static_cast<long long>(bytesPerPixel(image));
        return packedView(rgba.data(), image.hasDepth() ? depth.data() : nullptr, rect);
    }
};

}  // namespace

Piece binarySwap(const Communicator& comm, Image image, Rect active, const std::vector<int>& order,
                 const std::vector<std::pair<int, int>>& foldPairs, SwapStats* stats) {
    SwapStats unused;
    SwapStats& st = stats ? *stats : unused;
    st = {};
    const int size = comm.size();
    const int me = comm.rank();
    active = active.intersect(image.bounds());

    // Check the order and find everyone's visibility position.
    KDSWAP_CHECK_EQ(static_cast<int>(order.size()), size);
    std::vector<int> position(size, -1);
    for (int i = 0; i < size; ++i) {
        KDSWAP_CHECK(order[i] >= 0 && order[i] < size);
        KDSWAP_CHECK_EQ(position[order[i]], -1);  // a permutation: no rank twice
        position[order[i]] = i;
    }

    // The fold pairs: given, or the first adjacent pairs of the order.
    int pow2 = 1;
    while (pow2 * 2 <= size) pow2 *= 2;
    const int folds = size - pow2;
    std::vector<int> foldPartner(size, -1);
    auto link = [&](int a, int b) {
        KDSWAP_CHECK(a >= 0 && a < size && b >= 0 && b < size);
        KDSWAP_CHECK(foldPartner[a] == -1 && foldPartner[b] == -1);  // pairs are disjoint
        KDSWAP_CHECK_EQ(std::abs(position[a] - position[b]), 1);     // adjacent in the order
        foldPartner[a] = b;
        foldPartner[b] = a;
    };
    if (foldPairs.empty()) {
        for (int f = 0; f < folds; ++f) link(order[2 * f], order[2 * f + 1]);
    } else {
        KDSWAP_CHECK_EQ(static_cast<int>(foldPairs.size()), folds);
        for (const auto& [a, b] : foldPairs) link(a, b);
    }
    const std::uint32_t orderHash = hashOrder(order, foldPairs);

    // Survivors in visibility order: a fold pair is represented by its front member.
    std::vector<int> survivor;  // swap position → comm rank
    for (int i = 0; i < size; ++i) {
        survivor.push_back(order[i]);
        if (foldPartner[order[i]] >= 0) ++i;  // its partner is order[i + 1]: adjacent
    }
    KDSWAP_CHECK_EQ(static_cast<int>(survivor.size()), pow2);

    PixelView mine = viewOf(image);
    Inbox inbox;

    // Fold: the back member hands its active rectangle to the front one.
    if (const int partner = foldPartner[me]; partner >= 0) {
        ++st.exchanges;
        st.pixelBytesSentPerExchange.push_back(0);
        if (position[me] > position[partner]) {
            const Header h = makeHeader(active, image, orderHash);
            comm.send(&h, sizeof h, partner, headerTag(0));
            Requests sending;
            sendRect(comm, image, active, partner, 0, sending, st);
            sending.wait();
            return Piece{Rect{}, std::move(image)};
        }
        Header h;
        comm.recv(&h, sizeof h, partner, headerTag(0));
        checkHeader(h, image, orderHash, image.bounds());
        const Rect theirs = h.rect();
        Requests receiving;
        const ConstPixelView back = inbox.post(comm, image, theirs, partner, 0, receiving, st);
        const Rect grown = active.unite(theirs);
        clearOutside(mine, grown, active);  // pixels new to the active rectangle start empty
        receiving.wait();
        blendRect(mine, back, theirs, mine);  // this rank is in front
        st.pixelsBlended += theirs.area();
        active = grown;
    }

    // Swap rounds among the survivors.
    int pos = 0;
    while (survivor[pos] != me) ++pos;
    Rect region = image.bounds();
    for (int bit = 1, stage = 1; bit < pow2; bit *= 2, ++stage) {
        ++st.exchanges;
        st.pixelBytesSentPerExchange.push_back(0);
        const int partnerPos = pos ^ bit;
        const int partner = survivor[partnerPos];
        const auto [first, second] = splitRows(region);
        const bool keepFirst = (pos & bit) == 0;
        const Rect kept = keepFirst ? first : second;
        const Rect given = keepFirst ? second : first;
        const Rect keptActive = active.intersect(kept);
        const Rect sentActive = active.intersect(given);

        const Header mineHeader = makeHeader(sentActive, image, orderHash);
        Header theirsHeader;
        comm.sendRecv(&mineHeader, sizeof mineHeader, partner, &theirsHeader, sizeof theirsHeader,
                      partner, headerTag(stage));
        checkHeader(theirsHeader, image, orderHash, kept);
        const Rect theirs = theirsHeader.rect();

        Requests receiving, sending;
        const ConstPixelView received =
            inbox.post(comm, image, theirs, partner, stage, receiving, st);
        sendRect(comm, image, sentActive, partner, stage, sending, st);
        // The given half is still being read by the send; everything below touches only the
        // kept half.
        const Rect grown = keptActive.unite(theirs);
        clearOutside(mine, grown, keptActive);
        receiving.wait();
        // Lower position = nearer the eye: C = Cf + (1 − αf)·Cb with f the lower position.
        if (pos < partnerPos)
            blendRect(mine, received, theirs, mine);
        else
            blendRect(received, mine, theirs, mine);
        st.pixelsBlended += theirs.area();
        sending.wait();
        active = grown;
        region = kept;
    }

    // The piece is exact on its whole region: what no rank drew is transparent.
    clearOutside(mine, region, active);
    return Piece{region, std::move(image)};
}

}  // namespace kdswap::comp
