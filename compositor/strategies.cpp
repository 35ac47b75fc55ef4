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
// (composeRows); its last round may write into the root's frame instead of its own.#include
// "compositor/strategies.h"

#include <algorithm>

#include "compositor/engine.h"
#include "compositor/frame_clear.h"
#include "compositor/frame_convert.h"
#include "src/clock.h"
#include "src/log.h"

namespace kdswap::comp {
namespace detail {
namespace {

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
// unpack, several times slower than a contiguous one:
// docs/PERFORMANCE.md#why-the-code-is-as-it-is); columns only for a region shorter than k rows.
// Strip i = [lo + i·n/k, lo + (i+1)·n/k).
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

}  // namespace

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

}  // namespace detail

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
    thread_local detail::Engine engine;
    CompositeStats unused;
    CompositeStats& st = stats ? *stats : unused;
    st = {};
    return engine.run(comm, image, order, foldPairs, options, st);
}

}  // namespace kdswap::comp
