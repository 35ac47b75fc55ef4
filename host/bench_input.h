// The inputs of `kdswap bench composite` (host/bench_composite.h): its options, and each
// rank's image — k-d brick footprints for a camera, full-screen, or images dumped by
// `kdswap render --dump-images` — with the visibility order. Internal to the benchmark.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compositor/communicator.h"
#include "compositor/frame.h"

namespace kdswap::host::bench {

struct BenchOptions {
    std::string fill = "kd", from, size = "512x512", format = "rgba8", strategy = "binary-swap";
    std::string op = "over";
    std::string camera = "30,20", volumeDims = "512,512,512", json;
    bool depth = false, activeRects = true, rle = false, lz4 = false, check = false;
    bool vsIcet = false;
    bool shared = true;         // frames in a node-shared window: same-node rounds read in place
    bool halfMessages = false;  // rgba32f pixel messages carry half colours
    int radixK = 4, frames = 11;
    int nodeSize = 0;   // > 0: pretend nodes of that many consecutive ranks (SharedFrames)
    int bandKib = 256;  // raw messages in up to 4 bands of at least this many KiB
    int width = 512, height = 512;
};

// What every rank composites: its frame (cleared outside its active rectangle by toFrame) and
// the visibility order, with the k-d fold's pairs where the fill gives them.
struct BenchInput {
    comp::Frame original;
    std::vector<int> order;
    std::vector<std::pair<int, int>> folds;
};

// 1. This rank's image and the visibility order. The ranks agree on the outcome (a dump can be
// missing on one rank only): on a failure rank 0 prints the first one, and every rank gets
// nothing.
std::optional<BenchInput> makeInput(const BenchOptions& o, const comp::Communicator& comm,
                                    comp::PixelFormat format);

}  // namespace kdswap::host::bench
