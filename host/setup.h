// The host's setup of a run: parse the command line and the scene, validate them, read the
// volume's header and the transfer function — everything that can be checked before a render
// rank reads a voxel — and the setup message every rank receives (what a render rank needs to
// load its brick, or that the run ends here: help, info, or a bad input already reported).
#pragma once

#include <string>
#include <vector>

#include "host/options.h"
#include "session/brick_setup.h"
#include "src/label_table.h"
#include "src/transfer_function.h"
#include "src/volume.h"

namespace kdswap::host {

// How the setup ended on the host: go on rendering, stop with success (help, info), or stop
// with failure.
enum SetupStatus : int { kSetupRender = 0, kSetupExit = 1, kSetupFailed = 2 };

struct Setup {
    int status = kSetupFailed;
    int exitCode = 1;
    session::BrickSetup brick;
    bool sharedFrames = true;
    bool halfMessages = false;  // --half-messages
};

std::vector<char> encodeSetup(const Setup& setup);
Setup decodeSetup(const std::vector<char>& bytes);

// What the host knows of one volume before the render ranks read it.
struct HostVolume {
    VolumeInfo placed;  // header and placement (src/volume.h)
    TransferFunctionSpec tfSpec;
    bool tfGiven = false;
    LabelTable labels;                 // a label map's table file (empty: generated colours)
    std::vector<OpacityPoint> weight;  // weight fusion: the map over volume weightBy's value
    int steps = 1;                     // time steps (src/volume_series.h)
    std::vector<OpacityPoint> temporalOpacity;  // temporal enhancement's opacity map, if a file
};

// The host's view of the run: options plus what it derived from the volume headers.
struct HostState {
    RenderOptions options;
    VolumeInfo volume;  // the scene grid (src/scene_grid.h)
    std::vector<HostVolume> volumes;

    // Whether the frames go through the fused sample (several volumes, a label map, temporal
    // enhancement, or one volume loaded hidden).
    bool fused() const {
        return volumes.size() > 1 || options.first().label || options.first().temporal ||
               !options.first().visible;
    }
};

// Reads what the options name for one volume's classification: its transfer function (a
// preset, a file or the scene's inline object; none: the default ramp, set once the data
// range is known), label table, weight map and temporal opacity map. Throws kdswap::Error.
void loadVolumeTables(const VolumeOptions& options, HostVolume& volume);

// Parses, validates and checks the volume header (`kdswap info` runs here). Throws
// kdswap::Error with one line for bad input.
Setup hostSetup(int argc, char** argv, HostState& state);
// The same from options already parsed (a scene a session loads): validates them, reads the
// headers and tables into `state`. Throws kdswap::Error with one line.
Setup hostSetup(const RenderOptions& options, HostState& state);

}  // namespace kdswap::host
