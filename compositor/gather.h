// The gather after a composite (compositor/strategies.h): every rank's composited region onto
// one root's frame, in place, moving only the active part of each region (and nothing that the
// composite delivered into the root's frame already).
#pragma once

#include "compositor/communicator.h"
#include "compositor/frame.h"
#include "compositor/shared_frames.h"
#include "compositor/strategies.h"

namespace kdswap::comp {

// Gathers every rank's result onto `root`'s own `image`, in place: there it becomes the whole
// frame (transparent where no region covers; active = the frame); other ranks' images are
// untouched. Only region ∩ image.active travels, straight into place (root's own region does
// not move, and delivered results are there already: pass the `shared` of the composite).
// Collective over `comm`. Regions must not overlap and must lie inside the frame (checked on
// root with KDSWAP_CHECK); a delivered result needs `shared`.
// `halfMessages` (rgba32f, as CompositeOptions::halfMessages): pieces from ranks that do not
// share root's node in `shared` (every piece without it) travel as half-float colours.
void gatherInPlace(const Communicator& comm, int root, const CompositeResult& result, Frame& image,
                   const SharedFrames* shared = nullptr, bool halfMessages = false);
// The same on a copy: the frame on root, an empty Frame elsewhere; for tests.
Frame gatherBench(const Communicator& comm, int root, const Rect& region, Frame image);

}  // namespace kdswap::comp
