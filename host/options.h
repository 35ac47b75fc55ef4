// What the user asked for: the option structs the command line (host/command_line.h) and the
// scene file (host/scene_file.h) fill, merged (flags override the scene), and the checks and
// small parsers both share. Only the host parses them; render ranks receive what they need by
// broadcast.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host/compare.h"
#include "host/generate.h"
#include "src/camera.h"
#include "src/image.h"
#include "src/io/volume_io.h"
#include "src/render_style.h"
#include "src/resample.h"
#include "src/volume_options.h"

namespace kdswap::host {

constexpr int kMaxImageSize = 16384;

// A scene: its volumes (one or more, src/volume_options.h) and the fields of the whole scene.
struct RenderOptions {
    std::vector<VolumeOptions> volumes = std::vector<VolumeOptions>(1);
    Fusion fusion = Fusion::Intermix;      // how several volumes combine per sample
    BrickResolution brickRes{false, 256};  // default: 256³ per brick
    int width = 512;
    int height = 512;
    Camera camera;
    CameraOverrides cameraGiven;
    std::optional<double> sampleDistance;       // world units; default: the smallest spacing
    std::optional<double> opacityUnitDistance;  // world units; default: the mean spacing
    glm::vec3 background{0.0f};
    int frames = 1;
    double orbitDegrees = 0.0;  // total azimuth over the sequence
    int timePerFrame = 0;       // time steps each frame advances every series (--time-per-frame)
    std::string out = "kdswap.png";
    std::string stats;  // --stats FILE.json, empty for none
    ExrPixel exrPixel = ExrPixel::Float;
    bool depth = false;  // EXR Z channel
    float depthThreshold = 0.5f;
    bool quiet = false;         // no per-frame lines on stdout
    std::string dumpImages;     // folder for each render rank's first-frame brick image
    bool sharedFrames = true;   // ranks of one node composite in place (--no-shared: messages)
    bool halfMessages = false;  // --half-messages: pixel messages carry half-float colours
    long long maxMemory = 0;    // bytes a render rank may use for its brick; 0: the default
    std::string sceneFile;      // --scene, to refuse an output path that would overwrite it
    // --control: "stdin" or "unix:PATH" takes the frames from control commands
    // (docs/control-protocol.md) instead of --frames; empty: batch.
    std::string control;
    // `kdswap serve` (docs/viewer.md): the viewer's web server instead of --frames.
    bool serve = false;
    // --window: a desktop window on the host's display instead of --frames (docs/viewer.md).
    bool window = false;
    // A session of commands (viewer, window, control stream) rather than a batch.
    bool interactive() const { return serve || window || !control.empty(); }
    std::string bind = "127.0.0.1";
    int port = 8080;
    bool exitWhenIdle = false;
    // Interactive sessions (serve, --control): keep preview bricks at half the texels per axis
    // beside the full ones, for the viewer's level of detail and `render` with "preview".
    bool previewBricks = true;
    // The frame watchdog: seconds a render rank may take to render and composite a frame
    // before the host names it and ends every rank (0: wait however long it takes).
    double frameTimeout = 600.0;

    // How the volumes are drawn (host/scene_parameters.h).
    RenderMethod method = RenderMethod::Raycast;
    Classification classification = Classification::Pre;
    bool classificationGiven = false;  // several volumes default to post
    float earlyTermination = 0.99f;
    bool emptySpaceSkipping = true;
    bool occlusionPass = true;
    Clipping clip;

    int volumeCount() const { return static_cast<int>(volumes.size()); }
    // The first volume: the one of a one-volume scene, and what the scene's one-volume fields
    // ("volume", "transfer_function") and the flags before a second --volume set.
    const VolumeOptions& first() const { return volumes.front(); }
    VolumeOptions& first() { return volumes.front(); }
};

struct InfoOptions {
    std::string volume;
    std::optional<RawLayout> raw;
};

enum class CommandKind { Render, Info, Compare, Generate, Exit };

struct Command {
    CommandKind kind = CommandKind::Exit;
    RenderOptions render;
    InfoOptions info;
    CompareOptions compare;
    GenerateOptions generate;
    int exitCode = 0;         // for Exit (help, version)
    std::string exitMessage;  // printed by the host for Exit
};

// The options a session keeps when it loads a new scene (the scene decides the rest): where it
// writes (--out, --stats, --quiet), how it is driven (serve, --window, --control and theirs), and
// how the ranks hold and composite the bricks (--preview-bricks, --shared, --max-memory).
RenderOptions sessionOptions(const RenderOptions& options);

// Output path of frame `frame` of `frames`: "out.png" stays for one frame; a sequence becomes
// "out_0000.png", "out_0001.png", ...
std::string framePath(const std::string& out, int frame, int frames);

// Checks the options that need no volume: image size, output extension and folder, counts, and
// the styles (validateStyle).
void validateOptions(const RenderOptions& options);
// Checks what several volumes cannot do together, and what a style cannot do with a
// projection or a label map (one line naming it).
void validateStyle(const RenderOptions& options);

// Resolves a transfer-function name: a shipped preset ("mri", "ct") or a file path.
std::string resolvePreset(const std::string& name);

// The folder of a file path ("." for a bare name).
std::string folderOf(const std::string& path);

// "WxH" into the image size; `what` names the flag or field. Throws kdswap::Error.
void parseSize(const std::string& text, const std::string& what, RenderOptions& options);
// "native" or samples per brick axis, 2 to 2048. Throws kdswap::Error.
BrickResolution parseBrickRes(const std::string& text, const std::string& what);

}  // namespace kdswap::host
