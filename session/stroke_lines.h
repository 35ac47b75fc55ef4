// The strokes of a vector volume (docs/flow.md#strokes), traced by the render ranks together:
// the density seeds of the style, each stroke half its length against the flow and half along it
// from its seed (session/parallel_streamlines.h, RK4 at half a cell a step), joined tail to head
// and given to every render rank, which cuts them to its own brick (src/flow/stroke_geometry.h).
// The same strokes at any rank count: the tracing is.
#pragma once

#include <vector>

#include "compositor/communicator.h"
#include "session/brick_setup.h"
#include "src/flow/stroke_geometry.h"

namespace kdswap::session {

// Collective over `comm`. `step`: the time step of a series whose strokes are drawn. Throws
// kdswap::Error on every rank when the tracing failed (the first rank's message printed).
std::vector<Stroke> traceStrokes(const comp::Communicator& comm, const VolumeSpec& volume, int step,
                                 const Strokes& style);

}  // namespace kdswap::session
