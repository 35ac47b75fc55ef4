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
Piece binarySwap(const Communicator& comm, Image image, Rect active,
                 const std::vector<int>& order,
                 const std::vector<std::pair<int, int>>& foldPairs = {});

// Gathers every rank's piece onto `root` of `comm` (the world communicator: the host may hold
// no piece). Returns the assembled full image on root (transparent where no piece covers),
// an empty Image elsewhere.
Image gatherPieces(const Communicator& comm, int root, const Piece& piece, int width,
                   int height, bool withDepth);

}  // namespace kdswap::comp
