// `kdswap streamlines`: every rank traces the lines of its brick of a vector field
// (session/parallel_streamlines.h) and the host writes them as VTK PolyData (.vtp) with one line
// a seed, and prints what the integration cost. Its own program, as `kdswap bench` is: every rank
// parses the same command line, and the host prints its errors.
#pragma once

namespace kdswap::host {

// From MPI's start to its end; the exit code, the same on every rank.
int runStreamlines(int argc, char** argv);

}  // namespace kdswap::host
