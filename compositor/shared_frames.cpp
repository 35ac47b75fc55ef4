#include "compositor/shared_frames.h"

#include "src/log.h"

namespace kdswap::comp {
namespace {

constexpr std::size_t kAlign = 64;  // depth starts on a cache line of its own

std::size_t alignUp(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

}  // namespace

SharedFrames::SharedFrames(const Communicator& comm, BenchImage& image, int ranksPerNode)
    : image_(&image), rank_(comm.rank()) {
    KDSWAP_CHECK(ranksPerNode >= 0);
    const int size = comm.size();
    KDSWAP_CHECK_EQ(image.color.size(),
                    static_cast<std::size_t>(image.width) * image.height *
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

    if (ranksPerNode > 0) {
        // The pretend nodes must lie inside real ones for their windows to be shareable.
        MPI_Comm real;
        KDSWAP_MPI(MPI_Comm_split_type(comm.handle(), MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL,
                                       &real));
        int realSize = 0;
        KDSWAP_MPI(MPI_Comm_size(real, &realSize));
        KDSWAP_MPI(MPI_Comm_free(&real));
        KDSWAP_CHECK_EQ(comm.allMin(realSize), size);
        KDSWAP_MPI(MPI_Comm_split(comm.handle(), rank_ / ranksPerNode, rank_, &node_));
    } else {
        KDSWAP_MPI(MPI_Comm_split_type(comm.handle(), MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL,
                                       &node_));
    }
    int nodeSize = 0, nodeRank = 0;
    KDSWAP_MPI(MPI_Comm_size(node_, &nodeSize));
    KDSWAP_MPI(MPI_Comm_rank(node_, &nodeRank));
    std::vector<int> commRankOf(nodeSize);
    KDSWAP_MPI(MPI_Allgather(&rank_, 1, MPI_INT, commRankOf.data(), 1, MPI_INT, node_));

    const std::size_t colourBytes = image.color.size();
    const std::size_t bytes = alignUp(colourBytes) + image.depth.size() * sizeof(float);
    MPI_Info info;
    KDSWAP_MPI(MPI_Info_create(&info));
    // Each slot on its owner's NUMA node (first touch), not one block on the first rank's.
    KDSWAP_MPI(MPI_Info_set(info, "alloc_shared_noncontig", "true"));
    void* base = nullptr;
    KDSWAP_MPI(MPI_Win_allocate_shared(static_cast<MPI_Aint>(bytes), 1, info, node_, &base,
                                       &window_));
    KDSWAP_MPI(MPI_Info_free(&info));
    KDSWAP_MPI(MPI_Win_lock_all(MPI_MODE_NOCHECK, window_));

    colour_.assign(size, nullptr);
    depth_.assign(size, nullptr);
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
    MPI_Win_unlock_all(window_);
    MPI_Win_free(&window_);
    MPI_Comm_free(&node_);
}

bool SharedFrames::holds(const BenchImage& image) const {
    return image.color.data() == colour_[rank_] &&
           (image.depth.empty() ? depth_[rank_] == nullptr : image.depth.data() == depth_[rank_]);
}

void SharedFrames::sync() const { KDSWAP_MPI(MPI_Win_sync(window_)); }

}  // namespace kdswap::comp
