// The compositing engine of the benchmark (`kdswap bench composite`): ordered premultiplied
// over of BenchImages in any pixel format (rgba8, rgba16f, rgba32f, optional depth) with a
// choice of strategies (binary swap with a fold, 2-3 swap, radix-k, direct send) and message
// options (active rectangles, run-length active-pixel encoding, lz4). All strategies are one
// schedule of rounds (Peterka et al.'s radix-k view; IceT src/strategies/radixk.c): in a round,
// a group of ranks holding adjacent runs of the visibility order splits its common region into
// one part per member; every member sends each other member its pixels of that member's part
// and blends what it receives into its own part, as the messages arrive.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "compositor/bench_image.h"
#include "compositor/communicator.h"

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
    int radixK = 4;           // RadixK only; k = 2 is binary swap without the fold
    bool activeRects = true;  // only active rectangles travel (off: whole parts travel)
    bool rle = false;         // run-length encode transparent runs (IceT active pixels)
    bool lz4 = false;         // lz4-compress every pixel message (for slow networks)
};

// What one rank did in one composite.
struct CompositeStats {
    long long bytesSent = 0;  // pixel messages as sent (encoded), headers excluded
    long long bytesReceived = 0;
    long long pixelsBlended = 0;
    int rounds = 0;              // rounds this rank took part in (fold included)
    double blendSeconds = 0.0;   // over-blend and depth min
    double encodeSeconds = 0.0;  // rle/lz4 encode and lz4 decode
    double totalSeconds = 0.0;   // the whole composite; communicate = total − blend − encode
};

// The group factors each strategy uses for `count` ranks after its fold, and the number of
// ranks it folds first (exposed for tests and the ideal-time model).
std::vector<int> roundFactors(const CompositeOptions& options, int count, int* folded);

// Composites `image` (this rank's full frame, meaningful inside image.active) with every rank
// of `comm` in visibility order and returns the region of the frame this rank now owns; the
// composited pixels of that region are in `image` (exact on the whole region: what no rank
// drew is transparent). Folded-away ranks return an empty region.
//  - `order[i]` is the comm rank at visibility position i, front first (a permutation, the
//    same on every rank).
//  - `foldPairs`: for BinarySwap, the size − 2^⌊log2 size⌋ pairs to fold first (adjacent in
//    `order`), or empty to fold the first adjacent pairs of `order`; other strategies ignore
//    it and fold the first adjacent pairs.
// Buffers (receive, encode) are kept in a per-thread engine and reused across calls. On return
// image.active is the part of the returned region that any rank drew (the rest is cleared).
// Preconditions, checked with KDSWAP_CHECK on every rank alike: `order` is a permutation;
// every rank passes images of the same size, format and depth layout (partners compare them
// and the order hash in every header and abort on a mismatch).
Rect composite(const Communicator& comm, BenchImage& image, const std::vector<int>& order,
               const std::vector<std::pair<int, int>>& foldPairs, const CompositeOptions& options,
               CompositeStats* stats = nullptr);

// Gathers every rank's region of `image` onto `root`: the assembled frame there (transparent
// where no region covers; active = the whole frame), an empty BenchImage elsewhere. Only
// region ∩ image.active travels (composite() leaves image.active at the part of its region
// that any rank drew). Regions must not overlap.
BenchImage gatherBench(const Communicator& comm, int root, const Rect& region,
                       const BenchImage& image);
// The same into `out`, reused across frames on root (reallocated only when the size, format or
// depth layout changes); untouched elsewhere.
void gatherBench(const Communicator& comm, int root, const Rect& region, const BenchImage& image,
                 BenchImage& out);

// The serial reference: front-to-back over of the images, each taken as transparent outside
// its active rectangle (depth: the nearest). All of the same size, format and depth layout.
BenchImage compositeSerial(const std::vector<BenchImage>& frontToBack);

// Transparent black (and kNoDepth) outside image.active, then active = the whole frame.
void clearOutsideActive(BenchImage& image);

// Conversions between the renderer's float Image and BenchImage (rgba16f: round to nearest
// even; rgba8: round(255·v) clamped).
BenchImage toBench(const Image& image, const Rect& active, PixelFormat format, bool withDepth);
Image toImage(const BenchImage& image);

// Over-blend kernel throughput for `format` (pixels per second, best of a few runs on a
// `pixels`-pixel row set), for the ideal-time model.
double measureBlendRate(PixelFormat format, bool withDepth, int pixels);

// Which kernels the runtime dispatch picked ("avx2+f16c" or "generic").
const char* blendKernelName();

}  // namespace kdswap::comp
