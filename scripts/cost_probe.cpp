// Measures the three constants of the binary-swap cost model in docs/cluster.md on the machine it
// runs on: α (one-way latency of a small message), β (one-way bandwidth of large messages) by a
// ping-pong between world ranks 0 and 1, and γ (pixels a second of kdswap's premultiplied-over
// blend, comp::blendRect on RGBA float, in place as in the swap) on rank 0; and, at any rank
// count, the time of kdswap's binary swap (comp::composite, by messages: the model's case) on
// dense 512² and 1024² rgba32f frames, the points the model is checked against. Prints one JSON
// line.
// Not part of the build (the top-level CMake is not ours to change); build it by hand:
//   mpicxx -O2 -std=c++17 -DOMPI_SKIP_MPICXX -I. scripts/cost_probe.cpp
//       build/libkdswap_compositor.a build/libkdswap_core.a -llz4 -o build/cost_probe
//   mpirun -np 2 build/cost_probe       (α, β, γ and the P = 2 swap; -np 4, 8: the swap only)
//   mpirun --mca pml ob1 --mca btl tcp,self -np 2 build/cost_probe     (over TCP)
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "compositor/blend.h"
#include "compositor/frame_convert.h"
#include "compositor/strategies.h"
#include "src/image.h"

namespace {

// Median of `reps` timings of `body` (seconds).
template <typename F>
double medianSeconds(int reps, F body) {
    std::vector<double> t;
    for (int i = 0; i < reps; ++i) {
        const double start = MPI_Wtime();
        body();
        t.push_back(MPI_Wtime() - start);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// One-way time of a `bytes` message: half the round trip, median over blocks of `inner` trips.
double oneWaySeconds(int rank, std::vector<char>& buf, int bytes, int inner, int reps) {
    const int peer = 1 - rank;
    MPI_Barrier(MPI_COMM_WORLD);
    return medianSeconds(reps,
                         [&] {
                             for (int i = 0; i < inner; ++i) {
                                 if (rank == 0) {
                                     MPI_Send(buf.data(), bytes, MPI_BYTE, peer, 1, MPI_COMM_WORLD);
                                     MPI_Recv(buf.data(), bytes, MPI_BYTE, peer, 1, MPI_COMM_WORLD,
                                              MPI_STATUS_IGNORE);
                                 } else {
                                     MPI_Recv(buf.data(), bytes, MPI_BYTE, peer, 1, MPI_COMM_WORLD,
                                              MPI_STATUS_IGNORE);
                                     MPI_Send(buf.data(), bytes, MPI_BYTE, peer, 1, MPI_COMM_WORLD);
                                 }
                             }
                         }) /
           (2.0 * inner);
}

// Best of 11 binary swaps of a dense w × h frame, each timed on its slowest rank (a
// max-reduction of the per-rank times). The best, not the median: on a shared machine the noise
// only ever adds time.
double swapSeconds(int w, int h) {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const kdswap::comp::Communicator comm(MPI_COMM_WORLD);
    std::vector<int> order(size);
    for (int i = 0; i < size; ++i) order[i] = i;
    kdswap::Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) image.at(x, y) = glm::vec4(0.1f, 0.2f, 0.3f, 0.5f);
    const kdswap::comp::Frame frame =
        kdswap::comp::toFrame(image, image.bounds(), kdswap::comp::PixelFormat::Rgba32f, false);
    std::vector<double> t;
    for (int i = 0; i < 11; ++i) {
        kdswap::comp::Frame copy = frame;
        MPI_Barrier(MPI_COMM_WORLD);
        const double start = MPI_Wtime();
        kdswap::comp::composite(comm, copy, order, {}, kdswap::comp::CompositeOptions{});
        double mine = MPI_Wtime() - start, slowest = 0.0;
        MPI_Allreduce(&mine, &slowest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        t.push_back(slowest);
    }
    return *std::min_element(t.begin(), t.end());
}

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const double swap512 = swapSeconds(512, 512);
    const double swap1024 = swapSeconds(1024, 1024);
    if (size != 2) {
        if (rank == 0)
            std::printf("{\"ranks\": %d, \"swap_512_s\": %.3e, \"swap_1024_s\": %.3e}\n", size,
                        swap512, swap1024);
        MPI_Finalize();
        return 0;
    }

    // α: an 8-byte message. β: the slope between 1 MiB and 16 MiB messages, so the latency and
    // the per-message setup cancel: β = (16 MiB − 1 MiB) / (t16 − t1).
    std::vector<char> buf(16 << 20, 1);
    const double alpha = oneWaySeconds(rank, buf, 8, 1000, 21);
    const double t1 = oneWaySeconds(rank, buf, 1 << 20, 4, 11);
    const double t16 = oneWaySeconds(rank, buf, 16 << 20, 2, 11);
    const double beta = double((16 << 20) - (1 << 20)) / std::max(t16 - t1, 1e-9);

    if (rank == 0) {
        // γ: front over back into back on a 1024² RGBA float frame, as in a swap round.
        const int w = 1024, h = 1024;
        kdswap::Image front(w, h), back(w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float a = float((x * 7 + y * 3) % 256) / 255.0f;
                front.at(x, y) = glm::vec4(0.5f * a, 0.3f * a, 0.2f * a, a);
                back.at(x, y) = glm::vec4(0.2f, 0.4f, 0.1f, 0.7f);
            }
        const kdswap::Rect all{0, 0, w, h};
        const double blend = medianSeconds(21, [&] {
            kdswap::comp::blendRect(kdswap::comp::viewOf(front), kdswap::comp::viewOf(back), all,
                                    kdswap::comp::viewOf(back));
        });
        const double gamma = double(w) * h / blend;
        std::printf(
            "{\"ranks\": 2, \"swap_512_s\": %.3e, \"swap_1024_s\": %.3e, \"alpha_s\": %.3e, "
            "\"beta_bytes_per_s\": %.3e, \"one_way_1MiB_s\": %.3e, "
            "\"one_way_16MiB_s\": %.3e, \"gamma_pixels_per_s\": %.3e, \"pixel_bytes\": 16}\n",
            swap512, swap1024, alpha, beta, t1, t16, gamma);
    }
    MPI_Finalize();
    return 0;
}
