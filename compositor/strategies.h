// The compositing engine of the renderer and the benchmark (`kdswap bench composite`): Frames
// in any pixel format (rgba8, rgba16f, rgba32f, optional depth) blended in visibility order
// with one of the operators of compositor/blend_op.h (premultiplied over, max, min, sum), with
// a choice of strategies (binary swap with a fold, 2-3 swap, radix-k, direct send) and message
// options (active rectangles, run-length active-pixel encoding, lz4). All strategies are one
// schedule of rounds (Peterka et al.'s radix-k view; IceT src/strategies/radixk.c): in a round,
// a group of ranks holding adjacent runs of the visibility order splits its common region into
// one part per member; every member sends each other member its pixels of that member's part
// and blends what it receives into its own part, as the messages arrive. The gather of the
// results is compositor/gather.h; conversions from and to Image, compositor/frame_convert.h;
// the serial reference, compositor/compositor.h.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "compositor/blend_op.h"
#include "compositor/communicator.h"
#include "compositor/frame.h"
#include "compositor/shared_frames.h"

namespace kdswap::comp {

enum class Strategy {
    BinarySwap,    // fold to 2^⌊log2 P⌋, then rounds of 2
    BinarySwap23,  // fold to the largest 2^a·3^b ≤ P, then rounds of 2 or 3 (2-3 swap)
    RadixK,        // rounds of k (mixed factors of P: the largest divisor ≤ k, else a prime)
    DirectSend,    // one round of P
};

const char* strategyName(Strategy s);  // "binary-swap", "binary-swap-23", "radix-k", ...

struct CompositeOptions {
    Strategy strategy = Strategy::BinarySwap;
    // The blend (compositor/blend_op.h); depth, where frames carry it, is the nearest for every
    // op. Every rank must pass the same op (checked in every round header).
    BlendOp op = BlendOp::Over;
    int radixK = 4;           // RadixK only; k = 2 is binary swap without the fold
    bool activeRects = true;  // only active rectangles travel (off: whole parts travel)
    bool rle = false;         // run-length encode transparent runs (IceT active pixels)
    bool lz4 = false;         // lz4-compress every pixel message (for slow networks)
    // Raw pixel messages travel in up to 4 bands of rows, each blended while the next ones are
    // on the wire, none of less than this many bytes of the receiver's strip (every rank must
    // pass the same value).
    long long bandBytes = 256 << 10;
    // rgba32f frames: the pixel messages (rounds that do not read in place: a member on another
    // node, or no shared window) carry colours as halves (depth stays float), half the bytes on
    // the wire; the frames stay float. Each message rounds a channel once to the nearest half:
    // within 2^−12 for values in [0, 1], relative 2^−11 above (tests/compositor/strategies_test
    // derives the composite's bound). Every rank must pass the same value. Whole messages, not
    // bands. Other formats ignore it.
    bool halfMessages = false;
    // The frames live in a node's shared window (`image` must be the frame it holds): a round
    // whose members all share this node reads their pixels in place, raw. rle and lz4 are
    // message encodings; with either, every round sends messages.
    const SharedFrames* shared = nullptr;
    // With `shared`: the last round writes this rank's result straight into the frame of
    // `deliverTo` (a rank of the window's communicator, which may hold more processes than
    // `comm`: the renderer's host) when that rank shares this node and the round is read in
    // place (gatherInPlace onto that root then moves nothing for it). −1: results stay home.
    int deliverTo = -1;
};

// What a composite left on this rank.
struct CompositeResult {
    Rect region;             // the part of the frame this rank owns (empty when folded away)
    bool delivered = false;  // its pixels are in the root's frame already (options.deliverTo)
};

// What one rank did in one composite.
// One round of a composite on one rank: `index` 0 is the fold, 1.. the rounds after it (the
// same index on every rank); how it went (read in place, or by messages) and its seconds.
struct RoundRecord {
    int index = 0;
    bool inPlace = false;
    double seconds = 0.0;
};

struct CompositeStats {
    // Pixel bytes that left this rank for its partners, as sent (encoded) or as read in place
    // from its frame by partners on its node; headers excluded.
    long long bytesSent = 0;
    long long bytesReceived = 0;
    long long pixelsBlended = 0;
    int rounds = 0;         // rounds this rank took part in (fold included)
    int roundsInPlace = 0;  // of which read the partners' frames in place (shared)
    std::vector<long long> bytesSentPerRound;  // bytesSent by round, in order (fold first)
    std::vector<RoundRecord> roundLog;         // the rounds this rank took part in, in order
    double blendSeconds = 0.0;                 // the blend (options.op) and depth min
    double encodeSeconds = 0.0;                // rle/lz4 encode and lz4 decode
    double totalSeconds = 0.0;  // the whole composite; communicate = total − blend − encode
};

// The group factors each strategy uses for `count` ranks after its fold, and the number of
// ranks it folds first (exposed for tests and the ideal-time model).
std::vector<int> roundFactors(const CompositeOptions& options, int count, int* folded);

// Composites `image` (this rank's full frame, meaningful inside image.active) with every rank
// of `comm` in visibility order, blending with options.op, and returns the region of the frame
// this rank now owns. On return image.active is the part of that region that any rank drew,
// and its composited pixels are in `image` (or, when result.delivered, in the deliverTo rank's
// frame); the rest of the region is transparent and left unwritten (gatherInPlace clears it on the
// root). Folded-away ranks return an empty region.
//  - `order[i]` is the comm rank at visibility position i, front first (a permutation, the
//    same on every rank).
//  - `foldPairs`: for BinarySwap, the size − 2^⌊log2 size⌋ pairs to fold first (adjacent in
//    `order`), or empty to fold the first adjacent pairs of `order`; other strategies ignore
//    it and fold the first adjacent pairs.
// Buffers (receive, encode) are kept in a per-thread engine and reused across calls.
// Preconditions, checked with KDSWAP_CHECK on every rank alike: `order` is a permutation;
// every rank passes images of the same size, format and depth layout and the same op
// (partners compare them and the order hash in every header and abort on a mismatch).
CompositeResult composite(const Communicator& comm, Frame& image, const std::vector<int>& order,
                          const std::vector<std::pair<int, int>>& foldPairs,
                          const CompositeOptions& options, CompositeStats* stats = nullptr);

}  // namespace kdswap::comp
