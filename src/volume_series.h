// Time series of volumes: the steps of one volume, from a file pattern (`t%03d.nii.gz`, steps
// numbered from 0 or from 1, up to the first missing file), an explicit list of files (the
// scene's "series"), or the fourth dimension of a NIfTI file. Every step must have the first
// step's dims, type and placement. A step is opened when it is first read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "src/io/volume_io.h"

namespace kdswap {

// The files a printf-style pattern with one integer conversion (%d, %03d, …) names, from step 0
// (or 1 when 0 is missing) up to the first missing one. Throws kdswap::Error naming the pattern
// when it matches no file, or is not a pattern with exactly one integer conversion.
std::vector<std::string> expandSeriesPattern(const std::string& pattern);

// Whether `path` is a series pattern (holds a '%').
bool isSeriesPattern(const std::string& path);

class VolumeSeries {
  public:
    // `paths`: one file (its fourth dimension, if any, the steps) or one file per step.
    // Opens the first step; `raw` is the layout of headerless raw files (null otherwise).
    // `derive`: the scalar rendered of a vector field (src/flow/derived_fields.h; "" is its
    // speed).
    VolumeSeries(std::vector<std::string> paths, const RawLayout* raw,
                 const std::string& derive = "");

    int steps() const { return steps_; }
    const VolumeInfo& info() const { return info_; }  // of step 0 (the steps' shared layout)
    // Reads `box` of step `step` (0 … steps − 1). Throws kdswap::Error naming the step's file
    // when it disagrees with the first step.
    VolumeRegion read(const Box3i& box, int step);
    // VolumeSource::bufferBytes of the files: non-zero for compressed files, decoded as streams.
    long long bufferBytes() const;
    bool sequential() const;  // VolumeSource::sequential of the files
    // Opens every step's header now and checks it against the first (the host does, before
    // any frame, so that a bad step fails the run before anything is written).
    void checkEveryStep();

  private:
    VolumeSource& source(int step);
    std::vector<std::string> paths_;
    bool hasRaw_ = false;
    RawLayout raw_;
    std::string derive_;
    int steps_ = 1;
    VolumeInfo info_;
    std::vector<std::unique_ptr<VolumeSource>> sources_;  // per file, opened on first use
};

}  // namespace kdswap
