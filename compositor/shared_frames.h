// Node-local shared memory for the compositing engine. Every rank's working frame lives in its
// slot of one MPI-3 shared window per node (MPI_Win_allocate_shared over
// MPI_Comm_split_type(MPI_COMM_TYPE_SHARED)), so that a round between ranks of one node reads
// the partners' pixels where they lie instead of sending them: a message through shared memory
// costs the receiver a copy of every byte (and a strided one a pack as well), and the blend then
// reads the copy again. With delivery on, the last round writes each rank's result straight into
// the root's frame, which takes the final gather off the wire too. Ranks on other nodes still
// exchange messages (compositor/strategies.cpp picks per round).
//
// Synchronisation is the engine's message protocol, unchanged: a rank sends its round header
// only after its previous round is written, and MPI_Win_sync on both sides of every header
// orders the stores and loads (MPI-3 §11.7, the separate/unified memory model). The caller must
// not write a frame again until every rank has finished the gather of the frame (the benchmark
// takes a barrier before refilling its frames).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "compositor/communicator.h"
#include "compositor/frame.h"

namespace kdswap::comp {

class SharedFrames {
  public:
    // Collective over `comm` (the window's communicator, which must outlive this object):
    // allocates the window and lends `image`'s pixels to this rank's slot (contents kept).
    // Every rank passes an image of the same size, format and depth layout (checked). `image`
    // must outlive this object and keep its size while lent.
    // `ranksPerNode` > 0 pretends that nodes hold that many consecutive comm ranks (each a
    // window of its own; the rest talk by messages): a cluster's placement on one machine, for
    // tests and `kdswap bench composite --node-size`; cut out of the real nodes where those are
    // smaller (a window never spans two machines). 0: the real nodes.
    // A node whose /dev/shm (where Open MPI keeps shared windows) cannot hold all its frames
    // gets no window: its ranks composite by messages, and its first rank warns once.
    SharedFrames(const Communicator& comm, Frame& image, int ranksPerNode = 0);
    // Collective: the image gets its pixels back (copied out of the window), the window is freed.
    ~SharedFrames();
    SharedFrames(const SharedFrames&) = delete;
    SharedFrames& operator=(const SharedFrames&) = delete;

    // Ranks here are ranks of the window's communicator.
    // Whether `rank` is on this node (its frame can be read and written in place).
    bool local(int rank) const { return rank >= 0 && colour_[rank] != nullptr; }
    int localCount() const { return localCount_; }
    int size() const { return static_cast<int>(colour_.size()); }
    // `rank`'s frame (nullptr when not local): colour rows as in Frame, and depth (nullptr when
    // the frames have none).
    std::uint8_t* colourOf(int rank) const { return colour_[rank]; }
    float* depthOf(int rank) const { return depth_[rank]; }
    // The window rank of every rank of `comm` (a communicator over some of the same processes,
    // e.g. the render ranks inside the world); −1 for a process outside the window.
    std::vector<int> windowRanks(const Communicator& comm) const;
    // Whether `image` is the frame lent to this rank's slot.
    bool holds(const Frame& image) const;
    // Memory barrier for the window (MPI_Win_sync): after writing pixels, before signalling;
    // after being signalled, before reading.
    void sync() const;

  private:
    Frame* image_ = nullptr;
    MPI_Comm comm_ = MPI_COMM_NULL;  // not owned
    int rank_ = 0;
    MPI_Comm node_ = MPI_COMM_NULL;
    MPI_Win window_ = MPI_WIN_NULL;
    std::vector<std::uint8_t*> colour_;
    std::vector<float*> depth_;
    int localCount_ = 0;
};

}  // namespace kdswap::comp
