// MPI behind the compositor's communicator seam.
#include "compositor/communicator.h"

#include <climits>
#include <cstdio>

#include "src/log.h"

namespace kdswap::comp {

void mpiFailed(const char* call, int code, const char* file, int line) {
    char text[MPI_MAX_ERROR_STRING] = {};
    int length = 0;
    MPI_Error_string(code, text, &length);
    logError(fmt(file, ":", line, ": ", call, " failed: ", text));
    MPI_Abort(MPI_COMM_WORLD, 1);
    std::abort();
}

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
    KDSWAP_MPI(MPI_Comm_rank(comm_, &rank_));
    KDSWAP_MPI(MPI_Comm_size(comm_, &size_));
}

namespace {
int byteCount(std::size_t bytes) {
    KDSWAP_CHECK_LE(bytes, static_cast<std::size_t>(INT_MAX));
    return static_cast<int>(bytes);
}
}  // namespace

void Communicator::sendRecv(const void* sendData, std::size_t sendBytes, int dest,
                            void* recvData, std::size_t recvBytes, int source, int tag) const {
    KDSWAP_MPI(MPI_Sendrecv(sendData, byteCount(sendBytes), MPI_BYTE, dest, tag, recvData,
                            byteCount(recvBytes), MPI_BYTE, source, tag, comm_,
                            MPI_STATUS_IGNORE));
}

void Communicator::send(const void* data, std::size_t bytes, int dest, int tag) const {
    KDSWAP_MPI(MPI_Send(data, byteCount(bytes), MPI_BYTE, dest, tag, comm_));
}

void Communicator::recv(void* data, std::size_t bytes, int source, int tag) const {
    KDSWAP_MPI(MPI_Recv(data, byteCount(bytes), MPI_BYTE, source, tag, comm_, MPI_STATUS_IGNORE));
}

void Communicator::broadcast(void* data, std::size_t bytes, int root) const {
    KDSWAP_MPI(MPI_Bcast(data, byteCount(bytes), MPI_BYTE, root, comm_));
}

void Communicator::barrier() const { KDSWAP_MPI(MPI_Barrier(comm_)); }

int Communicator::allMin(int value) const {
    int result = value;
    KDSWAP_MPI(MPI_Allreduce(&value, &result, 1, MPI_INT, MPI_MIN, comm_));
    return result;
}

}  // namespace kdswap::comp
