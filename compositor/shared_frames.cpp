#include "compositor/shared_frames.h"

#include <sys/statvfs.h>

#include <cmath>

#include "src/log.h"

namespace kdswap::comp {
namespace {

constexpr std::size_t kAlign = 64;  // depth starts on a cache line of its own

std::size_t alignUp(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

}  // namespace

SharedFrames::SharedFrames(const Communicator& comm, Frame& image, int ranksPerNode)
    : image_(&image), comm_(comm.handle()), rank_(comm.rank()) {
    KDSWAP_CHECK(ranksPerNode >= 0);
    const int size = comm.size();
    KDSWAP_CHECK_EQ(image.color.size(), static_cast<std::size_t>(image.width) * image.height *
                                            bytesPerPixel(image.format));
    KDSWAP_CHECK(image.depth.empty() ||
                 image.depth.size() == static_cast<std::size_t>(image.width) * image.height);
    // Every rank the same layout, or partners would read past each other's frames.
    long long mine[4] = {image.width, image.height, static_cast<long long>(image.format),
                         static_cast<long long>(image.depth.size())};
    std::vector<long long> all(4 * size);
    comm.allGather(mine, sizeof mine, all.data());
    for (int r = 0; r < size; ++r)
        for (int k = 0; k < 4; ++k) KDSWAP_CHECK_EQ(all[4 * r + k], mine[k]);

    // The node's ranks share one window. Pretend nodes (ranksPerNode consecutive ranks) are cut
    // out of the real ones, so that a window never spans two machines.
    MPI_Comm real;
    KDSWAP_MPI(
        MPI_Comm_split_type(comm.handle(), MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &real));
    if (ranksPerNode > 0) {
        KDSWAP_MPI(MPI_Comm_split(real, rank_ / ranksPerNode, rank_, &node_));
        KDSWAP_MPI(MPI_Comm_free(&real));
    } else {
        node_ = real;
    }
    int nodeSize = 0, nodeRank = 0;
    KDSWAP_MPI(MPI_Comm_size(node_, &nodeSize));
    KDSWAP_MPI(MPI_Comm_rank(node_, &nodeRank));
    std::vector<int> commRankOf(nodeSize);
    KDSWAP_MPI(MPI_Allgather(&rank_, 1, MPI_INT, commRankOf.data(), 1, MPI_INT, node_));

    const std::size_t colourBytes = image.color.size();
    const std::size_t bytes = alignUp(colourBytes) + image.depth.size() * sizeof(float);
    colour_.assign(size, nullptr);
    depth_.assign(size, nullptr);

    // Room for the node's frames in /dev/shm (a full tmpfs faults the first write, SIGBUS):
    // the whole node agrees, so that every pair of ranks sees the same locality.
    struct statvfs fs {};
    const double freeBytes = statvfs("/dev/shm", &fs) == 0
                                 ? double(fs.f_bavail) * double(fs.f_frsize)
                                 : HUGE_VAL;  // no /dev/shm: let MPI pick its place
    const double needBytes = (double(bytes) + 65536.0) * nodeSize;
    int fits = freeBytes >= needBytes + 64.0 * (1 << 20) ? 1 : 0;  // keep 64 MiB for others
    KDSWAP_MPI(MPI_Allreduce(MPI_IN_PLACE, &fits, 1, MPI_INT, MPI_MIN, node_));
    if (!fits) {
        if (nodeRank == 0)
            logWarning(fmt("shared frames: this node's ", nodeSize, " frames need ",
                           static_cast<long long>(needBytes / (1 << 20)), " MiB of /dev/shm and ",
                           static_cast<long long>(freeBytes / (1 << 20)),
                           " MiB are free: its ranks composite by messages"));
        colour_[rank_] = image.color.data();  // only itself local; the image keeps its memory
        if (!image.depth.empty()) depth_[rank_] = image.depth.data();
        localCount_ = 1;
        comm.barrier();
        return;
    }

    MPI_Info info;
    KDSWAP_MPI(MPI_Info_create(&info));
    // Each slot on its owner's NUMA node (first touch), not one block on the first rank's.
    KDSWAP_MPI(MPI_Info_set(info, "alloc_shared_noncontig", "true"));
    void* base = nullptr;
    KDSWAP_MPI(
        MPI_Win_allocate_shared(static_cast<MPI_Aint>(bytes), 1, info, node_, &base, &window_));
    KDSWAP_MPI(MPI_Info_free(&info));
    KDSWAP_MPI(MPI_Win_lock_all(MPI_MODE_NOCHECK, window_));

    for (int n = 0; n < nodeSize; ++n) {
        MPI_Aint slotBytes = 0;
        int unit = 0;
        void* slot = nullptr;
        KDSWAP_MPI(MPI_Win_shared_query(window_, n, &slotBytes, &unit, &slot));
        KDSWAP_CHECK(static_cast<std::size_t>(slotBytes) >= bytes);  // may be page-rounded
        auto* p = static_cast<std::uint8_t*>(slot);
        colour_[commRankOf[n]] = p;
        if (!image.depth.empty())
            depth_[commRankOf[n]] = reinterpret_cast<float*>(p + alignUp(colourBytes));
    }
    localCount_ = nodeSize;
    image.color.lend(colour_[rank_]);
    if (!image.depth.empty()) image.depth.lend(depth_[rank_]);
    sync();
    comm.barrier();  // every slot filled before anyone reads
}

SharedFrames::~SharedFrames() {
    image_->color.reclaim();
    image_->depth.reclaim();
    if (window_ != MPI_WIN_NULL) {
        MPI_Win_unlock_all(window_);
        MPI_Win_free(&window_);
    }
    MPI_Comm_free(&node_);
}

std::vector<int> SharedFrames::windowRanks(const Communicator& comm) const {
    std::vector<int> ranks(comm.size());
    int same = MPI_UNEQUAL;
    KDSWAP_MPI(MPI_Comm_compare(comm.handle(), comm_, &same));
    if (same == MPI_IDENT || same == MPI_CONGRUENT) {
        for (int r = 0; r < comm.size(); ++r) ranks[r] = r;
        return ranks;
    }
    MPI_Group from, to;
    KDSWAP_MPI(MPI_Comm_group(comm.handle(), &from));
    KDSWAP_MPI(MPI_Comm_group(comm_, &to));
    std::vector<int> in(comm.size());
    for (int r = 0; r < comm.size(); ++r) in[r] = r;
    KDSWAP_MPI(MPI_Group_translate_ranks(from, comm.size(), in.data(), to, ranks.data()));
    KDSWAP_MPI(MPI_Group_free(&from));
    KDSWAP_MPI(MPI_Group_free(&to));
    for (int& r : ranks)
        if (r == MPI_UNDEFINED) r = -1;
    return ranks;
}

bool SharedFrames::holds(const Frame& image) const {
    return image.color.data() == colour_[rank_] &&
           (image.depth.empty() ? depth_[rank_] == nullptr : image.depth.data() == depth_[rank_]);
}

void SharedFrames::sync() const {
    if (window_ != MPI_WIN_NULL) KDSWAP_MPI(MPI_Win_sync(window_));
}

}  // namespace kdswap::comp
