// The scoped MPI runtime (see mpi_runtime.h).
#include "session/mpi_runtime.h"

#include <mpi.h>
#include <stdlib.h>

namespace kdswap::session {

MpiRuntime::MpiRuntime(int& argc, char**& argv) {
    // Open MPI reads this at MPI_Init; a user's setting wins.
    setenv("OMPI_MCA_mpi_yield_when_idle", "1", 0);
    // The host's control stream reads on a thread of its own; only the main thread calls MPI.
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    world_ = std::make_unique<comp::Communicator>(MPI_COMM_WORLD);
    self_ = std::make_unique<comp::Communicator>(MPI_COMM_SELF);
}

MpiRuntime::~MpiRuntime() {
    for (auto& c : splits_) {
        MPI_Comm handle = c->handle();
        c.reset();
        MPI_Comm_free(&handle);
    }
    self_.reset();
    world_.reset();
    MPI_Finalize();
}

const comp::Communicator* MpiRuntime::split(bool member) {
    MPI_Comm handle = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split(MPI_COMM_WORLD, member ? 0 : MPI_UNDEFINED, world_->rank(), &handle));
    if (handle == MPI_COMM_NULL) return nullptr;
    splits_.push_back(std::make_unique<comp::Communicator>(handle));
    return splits_.back().get();
}

int ranksOnThisNode(const comp::Communicator& comm) {
    MPI_Comm local = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split_type(comm.handle(), MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local));
    int n = 1;
    KDSWAP_MPI(MPI_Comm_size(local, &n));
    KDSWAP_MPI(MPI_Comm_free(&local));
    return n;
}

}  // namespace kdswap::session
