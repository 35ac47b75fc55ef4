// The thin seam between the compositor and MPI. Every MPI call goes through KDSWAP_MPI, which
// aborts all ranks with the failing call's name and MPI's message.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace kdswap::comp {

[[noreturn]] void mpiFailed(const char* call, int code, const char* file, int line);

#define KDSWAP_MPI(call)                                                       \
    do {                                                                       \
        const int kdswapCode_ = (call);                                        \
        if (kdswapCode_ != MPI_SUCCESS)                                        \
            ::kdswap::comp::mpiFailed(#call, kdswapCode_, __FILE__, __LINE__); \
    } while (0)

// Waiting without holding a core. Open MPI's waits spin; on a workstation the ranks share the
// cores with llvmpipe's threads, so a rank waiting for a partner that is still rendering slows
// that partner down. These poll for 2 ms from the start and from each completion (a transfer in
// fragments moves only while its ends poll), then sleep between polls (20 µs, doubling to
// 400 µs): a long wait costs the others next to nothing, and adds at most ~0.4 ms before a late
// partner's transfer starts moving. A wait whose partners are known to be at their ends (their
// header of this round has come) never sleeps: its transfer is under way, and sleeping would
// move it one fragment a sleep. An idle poll yields the core inside MPI (kdswap sets
// mpi_yield_when_idle unless the user did), and only there (see communicator.cpp).
enum class Partners {
    Anywhere,  // perhaps still rendering: poll for 2 ms, then sleep
    Present,   // posted their side already: poll until done
};
void waitAllQuietly(int count, MPI_Request* requests, Partners partners = Partners::Anywhere);
// Waits until one of `count` requests completes; returns its index (MPI_UNDEFINED when none
// was active).
int waitAnyQuietly(int count, MPI_Request* requests, Partners partners = Partners::Anywhere);

// Pending non-blocking operations; wait() completes them all. Destroying a set that still holds
// pending requests waits for them first, so buffers are never released under MPI's feet.
class Requests {
  public:
    Requests() = default;
    Requests(const Requests&) = delete;
    Requests& operator=(const Requests&) = delete;
    ~Requests();

    void wait(Partners partners = Partners::Anywhere);
    // Waits at most `seconds` for them all; true when all completed. Otherwise `done` (when
    // given) says which did, in the order they were posted, and the others stay pending.
    bool waitFor(double seconds, std::vector<bool>* done = nullptr);
    bool empty() const { return pending_.empty(); }
    std::size_t size() const { return pending_.size(); }
    // Waits until one of them completes and returns its index in the order they were posted
    // (each index once; -1 when none is pending any more).
    int waitAny(Partners partners = Partners::Anywhere);

  private:
    friend class Communicator;
    std::vector<MPI_Request> pending_;
};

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
    // The same, waiting at most `seconds` (≤ 0: however long it takes); false when it did not
    // complete by then (the job is then to be ended: the broadcast stays pending).
    bool broadcastWithin(void* data, std::size_t bytes, int root, double seconds) const;
    // Fixed-size gather: root receives size() blocks of `bytes` in rank order into `recvData`
    // (ignored on other ranks).
    void gather(const void* sendData, std::size_t bytes, void* recvData, int root) const;
    // Every rank receives size() blocks of `bytes` in rank order.
    void allGather(const void* sendData, std::size_t bytes, void* recvData) const;

    // Non-blocking transfers appended to `requests`. The *Rows forms move `rows` rows of
    // `rowBytes` bytes that lie `strideBytes` apart (a rectangle inside a frame buffer) without
    // packing; the two sides may use different strides. Zero bytes post nothing.
    void isend(const void* data, std::size_t bytes, int dest, int tag, Requests& requests) const;
    void irecv(void* data, std::size_t bytes, int source, int tag, Requests& requests) const;
    void isendRows(const void* data, int rows, std::size_t rowBytes, std::size_t strideBytes,
                   int dest, int tag, Requests& requests) const;
    void irecvRows(void* data, int rows, std::size_t rowBytes, std::size_t strideBytes, int source,
                   int tag, Requests& requests) const;

    void barrier() const;
    // Ends every rank of the job with `code` (MPI_Abort): for a rank that no message can reach.
    [[noreturn]] void abort(int code) const;
    // Every rank gets the minimum of `value` (used to agree on success at phase boundaries).
    int allMin(int value) const;
    // Element-wise over the ranks, in place: every rank gets the maximum, or the bitwise or;
    // or `root` gets the sum (the other ranks' arrays are left as they were).
    void allMax(double* values, int count) const;
    void allOr(std::uint8_t* values, int count) const;
    void sumTo(double* values, int count, int root) const;
    void sumTo(long long* values, int count, int root) const;
    // Every rank gets the element-wise sum (exact: integers).
    void allSum(long long* values, int count) const;
    // Personalized all-to-all of variable-size messages: outgoing[r] goes to rank r (size()
    // entries, empty ones allowed); returns what each rank sent this one, in rank order.
    std::vector<std::vector<char>> exchangeBytes(
        const std::vector<std::vector<char>>& outgoing) const;
    // Variable-size gather: `root` gets every rank's bytes in rank order (others: empty).
    std::vector<std::vector<char>> gatherBytes(const std::vector<char>& bytes, int root) const;

  private:
    MPI_Comm comm_;
    int rank_ = 0;
    int size_ = 1;
};

// The ranks of `parent` that share this process's node (MPI_COMM_TYPE_SHARED), in the parent's
// rank order: a communicator this object made and frees. Collective over `parent`.
class NodeCommunicator {
  public:
    explicit NodeCommunicator(const Communicator& parent);
    ~NodeCommunicator();
    NodeCommunicator(const NodeCommunicator&) = delete;
    NodeCommunicator& operator=(const NodeCommunicator&) = delete;

    const Communicator& comm() const { return comm_; }

  private:
    static MPI_Comm split(const Communicator& parent);
    MPI_Comm handle_;
    Communicator comm_;
};

}  // namespace kdswap::comp
