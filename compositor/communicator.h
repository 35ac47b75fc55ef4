// The thin seam between the compositor and MPI. Every MPI call goes through KDSWAP_MPI, which
// aborts all ranks with the failing call's name and MPI's message.
#pragma once

#include <cstddef>

#include <mpi.h>

namespace kdswap::comp {

[[noreturn]] void mpiFailed(const char* call, int code, const char* file, int line);

#define KDSWAP_MPI(call)                                                              \
    do {                                                                              \
        const int kdswapCode_ = (call);                                               \
        if (kdswapCode_ != MPI_SUCCESS)                                               \
            ::kdswap::comp::mpiFailed(#call, kdswapCode_, __FILE__, __LINE__);        \
    } while (0)

class Communicator {
public:
    explicit Communicator(MPI_Comm comm);

    MPI_Comm handle() const { return comm_; }
    int rank() const { return rank_; }
    int size() const { return size_; }

    // Blocking exchange with one partner (send and receive sizes in bytes may differ).
    void sendRecv(const void* sendData, std::size_t sendBytes, int dest, void* recvData,
                  std::size_t recvBytes, int source, int tag) const;
    void send(const void* data, std::size_t bytes, int dest, int tag) const;
    void recv(void* data, std::size_t bytes, int source, int tag) const;
    void broadcast(void* data, std::size_t bytes, int root) const;
    void barrier() const;
    // Every rank gets the minimum of `value` (used to agree on success at phase boundaries).
    int allMin(int value) const;

private:
    MPI_Comm comm_;
    int rank_ = 0;
    int size_ = 1;
};

}  // namespace kdswap::comp
