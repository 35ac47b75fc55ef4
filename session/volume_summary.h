// What the render ranks found in each volume's bricks, brought together once the bricks are
// loaded (at the start of a run, and when a session loads a new scene): the data range (for the
// default transfer function), the non-finite voxels (a warning), a label map's label values
// present, and a scalar volume's histogram (the viewer's transfer-function editor draws it).
#pragma once

#include <cstdint>
#include <vector>

#include "compositor/communicator.h"
#include "session/brick_setup.h"

namespace kdswap::session {

class RankBricks;

constexpr int kHistogramBins = 128;

struct VolumeSummary {
    double min = 0.0, max = 0.0;       // of the finite resampled values (every rank)
    long long nonFinite = 0;           // NaN/Inf voxels owned by the bricks (the host)
    std::vector<std::uint8_t> labels;  // label maps: RankBricks::labelsPresent (every rank)
    std::vector<double> histogram;     // scalar volumes: kHistogramBins over [min, max] (host)
};

// Collective over `world`: every rank calls it with the same `setup`; `bricks` is null on a rank
// without bricks (the host of a run with render ranks). The host (rank `host`) gets every field;
// the others the range and the labels.
std::vector<VolumeSummary> summarizeVolumes(const comp::Communicator& world, int host,
                                            const RankBricks* bricks, const BrickSetup& setup);

}  // namespace kdswap::session
