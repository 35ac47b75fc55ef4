// The kdswap program: rank 0 is the host (command line, scene, output) and ranks 1..N render;
// a single process does both jobs. See README.md "How a frame flows".
#pragma once

namespace kdswap::host {

// The whole program, from MPI_Init to MPI_Finalize. Returns the process exit code: 0, or
// non-zero on every rank when anything failed.
int run(int argc, char** argv);

}  // namespace kdswap::host
