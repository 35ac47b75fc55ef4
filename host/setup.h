// The host's setup of a run: parse the command line and the scene, validate them, read the
// volume's header and the transfer function — everything that can be checked before a render
// rank reads a voxel — and the setup message every rank receives (what a render rank needs to
// load its brick, or that the run ends here: help, info, or a bad input already reported).
#pragma once

#include <string>
#include <vector>

#include "host/options.h"
#include "node/render_rank.h"
#include "src/transfer_function.h"
#include "src/volume.h"

namespace kdswap::host {

// How the setup ended on the host: go on rendering, stop with success (help, info), or stop
// with failure.
enum SetupStatus : int { kSetupRender = 0, kSetupExit = 1, kSetupFailed = 2 };

struct Setup {
    int status = kSetupFailed;
    int exitCode = 1;
    node::BrickSetup brick;
    bool sharedFrames = true;
};

std::vector<char> encodeSetup(const Setup& setup);
Setup decodeSetup(const std::vector<char>& bytes);

// The host's view of the run: options plus what it derived from the volume header.
struct HostState {
    RenderOptions options;
    VolumeInfo volume;
    TransferFunctionSpec tfSpec;
    bool tfGiven = false;
};

// Parses, validates and checks the volume header (`kdswap info` runs here). Throws
// kdswap::Error with one line for bad input.
Setup hostSetup(int argc, char** argv, HostState& state);

}  // namespace kdswap::host
