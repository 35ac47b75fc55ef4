// The volumes' summary over the render ranks (see volume_summary.h).
#include "session/volume_summary.h"

#include <cmath>

#include "session/rank_bricks.h"
#include "src/frame_message.h"

namespace kdswap::session {

std::vector<VolumeSummary> summarizeVolumes(const comp::Communicator& world, int host,
                                            const RankBricks* rank, const BrickSetup& setup) {
    std::vector<VolumeSummary> out(setup.volumes.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
        const int i = static_cast<int>(k);
        VolumeSummary& d = out[k];
        // The range as two maxima: of −min and of max.
        double range[2] = {rank ? -rank->minValue(i) : -HUGE_VAL,
                           rank ? rank->maxValue(i) : -HUGE_VAL};
        world.allMax(range, 2);
        d.min = -range[0];
        d.max = range[1];
        d.nonFinite = rank ? rank->nonFinite(i) : 0;
        world.sumTo(&d.nonFinite, 1, host);
        if (setup.volumes[k].label) {
            d.labels = rank ? rank->labelsPresent(i) : std::vector<std::uint8_t>(kMaxLabels / 8, 0);
            world.allOr(d.labels.data(), static_cast<int>(d.labels.size()));
        } else {
            d.histogram = rank ? rank->histogram(i, d.min, d.max, kHistogramBins)
                               : std::vector<double>(kHistogramBins, 0.0);
            world.sumTo(d.histogram.data(), kHistogramBins, host);
        }
    }
    return out;
}

}  // namespace kdswap::session
