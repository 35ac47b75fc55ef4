// The command line of kdswap (CLI11): `render` (and `serve`, render driven from the viewer),
// `info`, `compare`, `generate`; `bench` is host/bench_composite.h's. The render flags override
// the scene file (host/scene_file.h) that --scene names, field by field; a repeated --volume
// takes the per-volume flags that follow it (host/volume_flags.h).
#pragma once

#include "host/options.h"

namespace kdswap::host {

// Parses argv. Throws kdswap::Error with one line for bad flags or scene fields.
Command parseCommandLine(int argc, char** argv);

}  // namespace kdswap::host
