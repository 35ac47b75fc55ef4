#pragma once
// Which ranks of a communicator run on one machine, told by their processor names (the
// hostname: each node of scripts/netcluster.sh has its own), not by the shared-memory split the
// compositor itself makes. The tests' expectations of in-place rounds and delivered pieces hold
// as written on one machine; across machines only for ranks that share one.
#include <mpi.h>

#include <string>
#include <vector>

#include "compositor/communicator.h"

namespace kdswap::comp {

class Machines {
  public:
    explicit Machines(const Communicator& comm) : names_(comm.size()) {
        char mine[MPI_MAX_PROCESSOR_NAME] = {};
        int length = 0;
        MPI_Get_processor_name(mine, &length);
        std::vector<char> all(static_cast<std::size_t>(comm.size()) * MPI_MAX_PROCESSOR_NAME);
        comm.allGather(mine, MPI_MAX_PROCESSOR_NAME, all.data());
        for (int r = 0; r < comm.size(); ++r) names_[r] = &all[r * MPI_MAX_PROCESSOR_NAME];
    }

    bool same(int a, int b) const { return names_[a] == names_[b]; }
    bool one() const {
        for (const std::string& name : names_)
            if (name != names_[0]) return false;
        return true;
    }

  private:
    std::vector<std::string> names_;
};

}  // namespace kdswap::comp
