// What a render rank needs to load its brick of every volume, as the host sends it: at the
// start of a run (inside host/setup.h's message) and when a session loads a new scene
// (FrameCommand::Load, session/frame_protocol.h).
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <vector>

#include "src/io/volume_io.h"
#include "src/resample.h"
#include "src/volume_series.h"

namespace kdswap::session {

// One volume of the scene, as a render rank opens it.
struct VolumeSpec {
    std::string path;  // file path or generator spec
    bool hasRaw = false;
    RawLayout raw;
    bool hasTransform = false;  // the scene's world-from-file transform (src/volume.h)
    glm::dmat4 transform{1.0};
    bool label = false;  // a label map: resampled nearest (src/resample.h)
    // A time series: one file per step (empty: `path` alone, whose fourth dimension, if any,
    // holds the steps); `step` the first frame's.
    std::vector<std::string> steps;
    int step = 0;
    bool temporal = false;  // temporal enhancement: the rate texels beside the brick
    // A vector field's derived scalar to render (src/flow/derived_fields.h; "": its speed).
    std::string derive;
};

// What a render rank needs to load its brick.
struct BrickSetup {
    std::vector<VolumeSpec> volumes;  // 1 to kMaxVolumes
    BrickResolution brickRes;
    std::string dumpDir;      // render --dump-images: each rank's first-frame brick image
    long long maxMemory = 0;  // bytes for the brick (src/memory_limit.h); 0: the default
    // Interactive sessions: beside the full bricks, preview bricks at half the texels per axis
    // (RenderParams::preview), resampled from the same voxels.
    bool previewBricks = false;
};

// A volume of `spec`, opened and placed (its header, and the scene's transform).
std::unique_ptr<VolumeSeries> openPlaced(const VolumeSpec& spec, VolumeInfo& placed);

// The tagged bytes of a BrickSetup (src/wire.h), and back. Malformed bytes throw
// kdswap::Error "wire: …".
std::vector<char> encodeBrickSetup(const BrickSetup& setup);
BrickSetup decodeBrickSetup(const std::vector<char>& bytes);

}  // namespace kdswap::session
