// The MPI runtime of one process, scoped: MPI starts when it is made (one thread calls MPI;
// others may run beside it) and ends when it goes, the communicators split from the world
// freed first. Every program of kdswap (the renderer, the benchmarks) holds one; nothing else
// calls MPI_Init or MPI_Finalize.
#pragma once

#include <memory>
#include <vector>

#include "compositor/communicator.h"

namespace kdswap::session {

class MpiRuntime {
  public:
    // Ranks waiting in MPI yield the core instead of spinning (Open MPI's mpi_yield_when_idle,
    // unless the user set it): on a workstation the host and render ranks share cores with
    // llvmpipe's threads, and oversubscribed benchmark ranks share them with each other.
    MpiRuntime(int& argc, char**& argv);
    ~MpiRuntime();
    MpiRuntime(const MpiRuntime&) = delete;
    MpiRuntime& operator=(const MpiRuntime&) = delete;

    const comp::Communicator& world() const { return *world_; }
    // MPI_COMM_SELF: this process alone.
    const comp::Communicator& self() const { return *self_; }

    // Collective over the world: the ranks that pass `member` true, in world order; null on the
    // others. The communicator lives as long as the runtime.
    const comp::Communicator* split(bool member);

  private:
    std::unique_ptr<comp::Communicator> world_, self_;
    std::vector<std::unique_ptr<comp::Communicator>> splits_;
};

// Collective over `comm`: how many of its ranks share this rank's node (for each one's share of
// the cores).
int ranksOnThisNode(const comp::Communicator& comm);

}  // namespace kdswap::session
