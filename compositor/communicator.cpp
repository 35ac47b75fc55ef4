// MPI behind the compositor's communicator seam.
#include "compositor/communicator.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "src/clock.h"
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

MPI_Comm NodeCommunicator::split(const Communicator& parent) {
    MPI_Comm node = MPI_COMM_NULL;
    KDSWAP_MPI(MPI_Comm_split_type(parent.handle(), MPI_COMM_TYPE_SHARED, parent.rank(),
                                   MPI_INFO_NULL, &node));
    return node;
}

NodeCommunicator::NodeCommunicator(const Communicator& parent)
    : handle_(split(parent)), comm_(handle_) {}

NodeCommunicator::~NodeCommunicator() { MPI_Comm_free(&handle_); }

namespace {
int byteCount(std::size_t bytes) {
    KDSWAP_CHECK_LE(bytes, static_cast<std::size_t>(INT_MAX));
    return static_cast<int>(bytes);
}

// `rows` blocks of `rowBytes` bytes, `strideBytes` apart. MPI keeps a committed type alive
// until the operations using it complete, so the caller frees it right after posting.
MPI_Datatype rowsType(int rows, std::size_t rowBytes, std::size_t strideBytes) {
    KDSWAP_CHECK_LE(rowBytes, strideBytes);
    MPI_Datatype type;
    KDSWAP_MPI(MPI_Type_create_hvector(rows, byteCount(rowBytes),
                                       static_cast<MPI_Aint>(strideBytes), MPI_BYTE, &type));
    KDSWAP_MPI(MPI_Type_commit(&type));
    return type;
}
}  // namespace

namespace {

// What one poll of a wait found.
enum class Poll { Done, Progressed, Waiting };

// Polls until `poll` says Done. MPI moves a transfer only inside its calls, and a message sent
// in fragments (a strided region on the node, every message over TCP) moves one fragment a
// poll, so a wait that sleeps between polls stalls it (a gather an order of magnitude slower:
// docs/PERFORMANCE.md#why-the-code-is-as-it-is). So the wait polls: until done when the partners
// are present, otherwise for 2 ms from its start and from every completion; a wait that long
// without any is a partner still rendering, and sleeps between polls (20 µs, doubling to 400 µs) so
// as not to take its core. Each idle poll yields the core once, inside MPI (kdswap sets
// mpi_yield_when_idle, session/mpi_runtime.cpp). A second sched_yield of ours after it made a wait
// notice its partner's message late where ranks outnumber the cores (Linux's EEVDF scheduler moves
// a task's deadline back a slice at every yield; docs/PERFORMANCE.md#why-the-code-is-as-it-is).
template <typename PollOnce>
void pollQuietly(Partners partners, PollOnce poll) {
    constexpr auto kPollFor = std::chrono::milliseconds(2);
    const bool maySleep = partners == Partners::Anywhere;
    auto pollUntil = Clock::now() + kPollFor;
    long sleepNs = 20000;
    for (;;) {
        const Poll p = poll();
        if (p == Poll::Done) return;
        if (p == Poll::Progressed) {
            pollUntil = Clock::now() + kPollFor;
            sleepNs = 20000;
            continue;
        }
        if (!maySleep || Clock::now() < pollUntil) continue;
        const timespec pause{0, sleepNs};
        nanosleep(&pause, nullptr);
        sleepNs = std::min(sleepNs * 2, 400000L);
    }
}

// One MPI_Testsome over `requests`: Done when none is active any more (completed requests
// become MPI_REQUEST_NULL), Progressed when some completed.
Poll testSome(int count, MPI_Request* requests, std::vector<int>& indices) {
    int completed = 0;
    KDSWAP_MPI(MPI_Testsome(count, requests, &completed, indices.data(), MPI_STATUSES_IGNORE));
    if (completed == MPI_UNDEFINED) return Poll::Done;
    return completed > 0 ? Poll::Progressed : Poll::Waiting;
}

}  // namespace

void waitAllQuietly(int count, MPI_Request* requests, Partners partners) {
    if (count <= 0) return;
    // Every round of every frame waits here: the index buffer is kept, not made each time.
    thread_local std::vector<int> indices;
    if (indices.size() < static_cast<std::size_t>(count)) indices.resize(count);
    pollQuietly(partners, [&] { return testSome(count, requests, indices); });
}

int waitAnyQuietly(int count, MPI_Request* requests, Partners partners) {
    int index = MPI_UNDEFINED;
    pollQuietly(partners, [&] {
        int flag = 0;
        KDSWAP_MPI(MPI_Testany(count, requests, &index, &flag, MPI_STATUS_IGNORE));
        return flag != 0 ? Poll::Done : Poll::Waiting;
    });
    return index;
}

Requests::~Requests() {
    if (!pending_.empty()) wait();
}

bool Requests::waitFor(double seconds, std::vector<bool>* done) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    const int count = static_cast<int>(pending_.size());
    std::vector<int> indices(pending_.size());
    bool all = count == 0;
    pollQuietly(Partners::Anywhere, [&] {
        const Poll p = testSome(count, pending_.data(), indices);
        all = p == Poll::Done;
        return all || Clock::now() >= deadline ? Poll::Done : p;
    });
    if (all) {
        pending_.clear();
        return true;
    }
    if (done) {
        // A completed request is MPI_REQUEST_NULL now, which MPI_Test reports complete.
        done->assign(pending_.size(), false);
        for (std::size_t i = 0; i < pending_.size(); ++i) {
            int one = 0;
            KDSWAP_MPI(MPI_Test(&pending_[i], &one, MPI_STATUS_IGNORE));
            (*done)[i] = one != 0;
        }
    }
    return false;
}

int Requests::waitAny(Partners partners) {
    const int index = waitAnyQuietly(static_cast<int>(pending_.size()), pending_.data(), partners);
    return index == MPI_UNDEFINED ? -1 : index;
}

void Requests::wait(Partners partners) {
    if (pending_.empty()) return;
    waitAllQuietly(static_cast<int>(pending_.size()), pending_.data(), partners);
    pending_.clear();
}

void Communicator::sendRecv(const void* sendData, std::size_t sendBytes, int dest, void* recvData,
                            std::size_t recvBytes, int source, int tag) const {
    KDSWAP_MPI(MPI_Sendrecv(sendData, byteCount(sendBytes), MPI_BYTE, dest, tag, recvData,
                            byteCount(recvBytes), MPI_BYTE, source, tag, comm_, MPI_STATUS_IGNORE));
}

void Communicator::send(const void* data, std::size_t bytes, int dest, int tag) const {
    KDSWAP_MPI(MPI_Send(data, byteCount(bytes), MPI_BYTE, dest, tag, comm_));
}

void Communicator::recv(void* data, std::size_t bytes, int source, int tag) const {
    KDSWAP_MPI(MPI_Recv(data, byteCount(bytes), MPI_BYTE, source, tag, comm_, MPI_STATUS_IGNORE));
}

void Communicator::broadcast(void* data, std::size_t bytes, int root) const {
    MPI_Request request;
    KDSWAP_MPI(MPI_Ibcast(data, byteCount(bytes), MPI_BYTE, root, comm_, &request));
    waitAllQuietly(1, &request);
}

bool Communicator::broadcastWithin(void* data, std::size_t bytes, int root, double seconds) const {
    if (seconds <= 0) {
        broadcast(data, bytes, root);
        return true;
    }
    Requests requests;
    MPI_Request request;
    KDSWAP_MPI(MPI_Ibcast(data, byteCount(bytes), MPI_BYTE, root, comm_, &request));
    requests.pending_.push_back(request);
    if (requests.waitFor(seconds)) return true;
    requests.pending_.clear();  // left to MPI_Abort
    return false;
}

void Communicator::gather(const void* sendData, std::size_t bytes, void* recvData, int root) const {
    MPI_Request request;
    KDSWAP_MPI(MPI_Igather(sendData, byteCount(bytes), MPI_BYTE, recvData, byteCount(bytes),
                           MPI_BYTE, root, comm_, &request));
    waitAllQuietly(1, &request);
}

void Communicator::allGather(const void* sendData, std::size_t bytes, void* recvData) const {
    MPI_Request request;
    KDSWAP_MPI(MPI_Iallgather(sendData, byteCount(bytes), MPI_BYTE, recvData, byteCount(bytes),
                              MPI_BYTE, comm_, &request));
    waitAllQuietly(1, &request);
}

void Communicator::isend(const void* data, std::size_t bytes, int dest, int tag,
                         Requests& requests) const {
    if (bytes == 0) return;
    MPI_Request request;
    KDSWAP_MPI(MPI_Isend(data, byteCount(bytes), MPI_BYTE, dest, tag, comm_, &request));
    requests.pending_.push_back(request);
}

void Communicator::irecv(void* data, std::size_t bytes, int source, int tag,
                         Requests& requests) const {
    if (bytes == 0) return;
    MPI_Request request;
    KDSWAP_MPI(MPI_Irecv(data, byteCount(bytes), MPI_BYTE, source, tag, comm_, &request));
    requests.pending_.push_back(request);
}

void Communicator::isendRows(const void* data, int rows, std::size_t rowBytes,
                             std::size_t strideBytes, int dest, int tag, Requests& requests) const {
    if (rows <= 0 || rowBytes == 0) return;
    if (rows == 1 || rowBytes == strideBytes) {
        isend(data, rows * rowBytes, dest, tag, requests);
        return;
    }
    MPI_Datatype type = rowsType(rows, rowBytes, strideBytes);
    MPI_Request request;
    KDSWAP_MPI(MPI_Isend(data, 1, type, dest, tag, comm_, &request));
    KDSWAP_MPI(MPI_Type_free(&type));
    requests.pending_.push_back(request);
}

void Communicator::irecvRows(void* data, int rows, std::size_t rowBytes, std::size_t strideBytes,
                             int source, int tag, Requests& requests) const {
    if (rows <= 0 || rowBytes == 0) return;
    if (rows == 1 || rowBytes == strideBytes) {
        irecv(data, rows * rowBytes, source, tag, requests);
        return;
    }
    MPI_Datatype type = rowsType(rows, rowBytes, strideBytes);
    MPI_Request request;
    KDSWAP_MPI(MPI_Irecv(data, 1, type, source, tag, comm_, &request));
    KDSWAP_MPI(MPI_Type_free(&type));
    requests.pending_.push_back(request);
}

void Communicator::barrier() const {
    MPI_Request request;
    KDSWAP_MPI(MPI_Ibarrier(comm_, &request));
    waitAllQuietly(1, &request);
}

void Communicator::allMax(double* values, int count) const {
    KDSWAP_MPI(MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_MAX, comm_));
}

void Communicator::allOr(std::uint8_t* values, int count) const {
    KDSWAP_MPI(MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_UNSIGNED_CHAR, MPI_BOR, comm_));
}

void Communicator::sumTo(double* values, int count, int root) const {
    KDSWAP_MPI(MPI_Reduce(rank_ == root ? MPI_IN_PLACE : values, values, count, MPI_DOUBLE, MPI_SUM,
                          root, comm_));
}

void Communicator::sumTo(long long* values, int count, int root) const {
    KDSWAP_MPI(MPI_Reduce(rank_ == root ? MPI_IN_PLACE : values, values, count, MPI_LONG_LONG,
                          MPI_SUM, root, comm_));
}

void Communicator::allSum(long long* values, int count) const {
    MPI_Request request;
    KDSWAP_MPI(
        MPI_Iallreduce(MPI_IN_PLACE, values, count, MPI_LONG_LONG, MPI_SUM, comm_, &request));
    waitAllQuietly(1, &request);
}

namespace {

// Byte counts as MPI's int counts and displacements; throws past 2 GiB a rank pair.
std::vector<int> displacements(const std::vector<int>& counts) {
    std::vector<int> at(counts.size(), 0);
    long long sum = 0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        at[i] = static_cast<int>(sum);
        sum += counts[i];
        KDSWAP_CHECK_LT(sum, 1LL << 31);
    }
    return at;
}

}  // namespace

std::vector<std::vector<char>> Communicator::exchangeBytes(
    const std::vector<std::vector<char>>& outgoing) const {
    KDSWAP_CHECK_EQ(static_cast<int>(outgoing.size()), size_);
    std::vector<int> sendCounts(static_cast<std::size_t>(size_)), recvCounts(sendCounts.size());
    std::vector<char> sendData;
    for (int r = 0; r < size_; ++r) {
        const std::vector<char>& m = outgoing[static_cast<std::size_t>(r)];
        KDSWAP_CHECK_LT(static_cast<long long>(m.size()), 1LL << 31);
        sendCounts[static_cast<std::size_t>(r)] = static_cast<int>(m.size());
        sendData.insert(sendData.end(), m.begin(), m.end());
    }
    MPI_Request request;
    KDSWAP_MPI(MPI_Ialltoall(sendCounts.data(), 1, MPI_INT, recvCounts.data(), 1, MPI_INT, comm_,
                             &request));
    waitAllQuietly(1, &request);
    const std::vector<int> sendAt = displacements(sendCounts), recvAt = displacements(recvCounts);
    std::vector<char> recvData(static_cast<std::size_t>(recvAt.back() + recvCounts.back()));
    KDSWAP_MPI(MPI_Ialltoallv(sendData.data(), sendCounts.data(), sendAt.data(), MPI_BYTE,
                              recvData.data(), recvCounts.data(), recvAt.data(), MPI_BYTE, comm_,
                              &request));
    waitAllQuietly(1, &request);
    std::vector<std::vector<char>> incoming(static_cast<std::size_t>(size_));
    for (std::size_t r = 0; r < incoming.size(); ++r)
        incoming[r].assign(recvData.begin() + recvAt[r],
                           recvData.begin() + recvAt[r] + recvCounts[r]);
    return incoming;
}

std::vector<std::vector<char>> Communicator::gatherBytes(const std::vector<char>& bytes,
                                                         int root) const {
    KDSWAP_CHECK_LT(static_cast<long long>(bytes.size()), 1LL << 31);
    const int count = static_cast<int>(bytes.size());
    std::vector<int> counts(static_cast<std::size_t>(size_), 0);
    gather(&count, sizeof count, counts.data(), root);
    std::vector<int> at(counts.size(), 0);
    std::vector<char> all;
    if (rank_ == root) {
        at = displacements(counts);
        all.resize(static_cast<std::size_t>(at.back() + counts.back()));
    }
    MPI_Request request;
    KDSWAP_MPI(MPI_Igatherv(bytes.data(), count, MPI_BYTE, all.data(), counts.data(), at.data(),
                            MPI_BYTE, root, comm_, &request));
    waitAllQuietly(1, &request);
    std::vector<std::vector<char>> out(rank_ == root ? counts.size() : 0);
    for (std::size_t r = 0; r < out.size(); ++r)
        out[r].assign(all.begin() + at[r], all.begin() + at[r] + counts[r]);
    return out;
}

void Communicator::abort(int code) const {
    MPI_Abort(comm_, code);
    std::_Exit(code);  // MPI_Abort does not return; should it, the rank still ends
}

int Communicator::allMin(int value) const {
    int result = value;
    MPI_Request request;
    KDSWAP_MPI(MPI_Iallreduce(&value, &result, 1, MPI_INT, MPI_MIN, comm_, &request));
    waitAllQuietly(1, &request);
    return result;
}

}  // namespace kdswap::comp
