// Sort-last compositing of premultiplied RGBA float images (with optional depth) in
// visibility order: the serial ordered-over reference and the parallel binary swap.
#pragma once

#include <utility>
#include <vector>

#include "compositor/communicator.h"
#include "src/image.h"

namespace kdswap::comp {

// Composites images front to back with premultiplied over (depth: the nearest). All images
// have the same size; the result has depth when the inputs do.
Image compositeSerial(const std::vector<Image>& frontToBack);

// This rank's share of the final image after a parallel composite.
struct Piece {
    Rect region;  // the part of the frame this rank owns (may be empty)
    Image image;  // full-frame size; valid inside `region` (pixels outside are unspecified)
};

// What one rank's binary swap moved and blended (for tests and timing logs).
struct SwapStats {
    long long pixelBytesSent = 0;  // RGBA (+ depth) payload only, rectangle headers excluded
    long long pixelBytesReceived = 0;
    long long pixelsBlended = 0;
    int exchanges = 0;                                 // fold + swap rounds this rank took part in
    std::vector<long long> pixelBytesSentPerExchange;  // one entry per exchange, in order
};

// Binary swap among all ranks of `comm`, for any size ≥ 1.
//  - `image` is this rank's full-frame image, meaningful inside `active` (outside it is taken
//    as transparent and never read; `active` may be empty).
//  - `order[i]` is the comm rank at visibility position i, front first; every rank passes
//    the same order, a permutation of 0..size−1.
//  - `foldPairs` lists pairs of comm ranks to fold first when size is not a power of two (the
//    k-d tree's deepest sibling pairs); each pair must be adjacent in `order`. Exactly
//    size − 2^⌊log2 size⌋ pairs, or empty to fold the first adjacent pairs of `order`.
// Only active rectangles travel. Every rank ends with its piece; folded-away ranks end with an
// empty region. The image buffer may be reused for the piece.
//
// How it works. Let P = 2^⌊log2 size⌋. Fold: in each of the size − P pairs the member behind
// in `order` sends its active rectangle to the one in front, which blends it under its own
// (front over back) and goes on; the sender returns an empty piece. The P survivors, taken in
// visibility order, get positions p = 0..P−1 (each stands for a contiguous run of `order`). In
// round k = 0..log2 P − 1 the partner is p XOR 2^k: both halve the current region (first the
// whole frame) into top and bottom rows (left and right for one row), the one whose bit k is 0
// keeping the first half; partners swap rectangle headers (16 bytes plus checks), then each sends
// (own active ∩ given half) and blends what it receives with the lower position in front. The new
// active rectangle is the bounding box of (own active ∩ kept half) ∪ (partner active ∩ kept half);
// pixels newly inside it are cleared first. The returned piece is exact on its whole region:
// pixels of the region outside the final active rectangle are transparent.
//
// Preconditions (violations abort through KDSWAP_CHECK, on every rank alike because every
// rank checks the same arguments): `order` is a permutation of 0..size−1; `foldPairs` is empty
// or has exactly size − P disjoint pairs, each adjacent in `order`. Across ranks: the same
// `order` and `foldPairs`, and images of the same size and depth layout — partners compare
// both (frame size, depth flag and a hash of the order) in every header and abort on a
// mismatch; ranks that disagree on who their partner is cannot be detected and deadlock.
// `active` is clipped to the image bounds. `stats`, when given, is reset and filled.
Piece binarySwap(const Communicator& comm, Image image, Rect active, const std::vector<int>& order,
                 const std::vector<std::pair<int, int>>& foldPairs = {},
                 SwapStats* stats = nullptr);

// Gathers every rank's piece onto `root` of `comm` (the world communicator: the host may hold
// no piece). Returns the assembled full image on root (transparent where no piece covers),
// an empty Image elsewhere. One small gather of the regions, then each non-empty region's rows
// travel straight into place in the root's frame (no packing on either side). Pieces with a
// non-empty region must have a width × height image (with depth when `withDepth`); regions
// must lie in the frame and not overlap (root checks, and aborts otherwise). A rank with an
// empty region sends only its 16-byte header.
Image gatherPieces(const Communicator& comm, int root, const Piece& piece, int width, int height,
                   bool withDepth);

}  // namespace kdswap::comp
