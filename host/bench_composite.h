// `kdswap bench composite`: times the compositing strategies of compositor/strategies.h on
// synthetic or dumped per-rank images, next to an in-run ideal (see bench_composite.cpp).
#pragma once

namespace kdswap::host {

// The whole `kdswap bench ...` command, MPI_Init to MPI_Finalize; argv[1] is "bench".
// Returns the exit code (the same on every rank).
int runBench(int argc, char** argv);

}  // namespace kdswap::host
