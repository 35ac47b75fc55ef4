// What the user asked for: the command line and the scene file, merged (flags override the
// scene). Only the host parses them; render ranks receive what they need by broadcast.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "host/compare.h"
#include "host/generate.h"
#include "src/camera.h"
#include "src/image.h"
#include "src/render_style.h"
#include "src/resample.h"
#include "src/volume_io.h"

namespace kdswap::host {

constexpr int kMaxImageSize = 16384;

// One volume of the scene and how it is drawn. The first volume's are RenderOptions' own
// (a one-volume scene is what it always was); the others, from `--volume` repeated or the
// scene's "volumes", are RenderOptions::moreVolumes.
struct VolumeOptions {
    std::string volume;                   // file path or generator spec
    std::optional<RawLayout> raw;         // layout of a headerless raw file
    std::optional<glm::dmat4> transform;  // scene "transform": world from the file's world
    std::string transferFunction;         // preset name, file path, or empty (grey ramp)
    std::string transferFunctionJson;     // inline preset from the scene file
    std::string transferFunctionWhat;     // where the inline preset came from, for messages
    VolumeStyle style;
    // Gradient opacity: a preset name or a file (`gradientOpacity`), or inline points from the
    // scene (`gradientOpacityJson`), given by `gradientOpacityWhat` (the flag, or the scene file
    // and field); style.gradientOpacity says
    // whether either is set. Evaluated on the host once the transfer function's range is known.
    std::string gradientOpacity;
    std::string gradientOpacityJson;
    std::string gradientOpacityWhat;
    bool depthCueRangeGiven = false;  // style.depthCue.near/far came from the user
    bool visible = true;              // --hidden, scene "visible"
    // A label map (--label): nearest sampling and a categorical table (src/label_table.h)
    // from `labelTable`, or distinct generated colours when it is empty; `labelHide` lists
    // labels not drawn, `labelOpacity` scales every label's opacity.
    bool label = false;
    std::string labelTable;
    std::vector<int> labelHide;
    double labelOpacity = 1.0;
    // Weight fusion (--weight-by VOLUME:FILE): this volume's opacity times the opacity map in
    // `weightFile` of volume `weightBy`'s value (0-based here; the flag counts from 1).
    int weightBy = -1;
    std::string weightFile;
    // A time series (src/volume_series.h): the scene's "series" files, else `volume` names
    // them (a pattern such as t%03d.nii.gz, or a NIfTI file's fourth dimension). `time`: the
    // step of the first frame (--time).
    std::vector<std::string> series;
    int time = 0;
    // Temporal enhancement (docs/fusion.md#time-series): |∂f/∂t| (data units per step) at each
    // sample mixes the colour towards `temporalColour` by a ramp over [0, rate max], and
    // scales the opacity by the map in `temporalOpacity`, or keeps only the band
    // `temporalBand`; rate max: `temporalRateMax`, or a quarter of the data range.
    bool temporal = false;
    glm::vec3 temporalColour{1.0f, 0.15f, 0.1f};
    std::optional<glm::dvec2> temporalBand;
    std::string temporalOpacity;
    double temporalRateMax = 0.0;
};

struct RenderOptions : VolumeOptions {
    std::vector<VolumeOptions> moreVolumes;  // the volumes after the first
    Fusion fusion = Fusion::Intermix;        // how several volumes combine per sample
    BrickResolution brickRes{false, 256};    // default: 256³ per brick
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

    // How the volumes are drawn (host/style_options.h).
    RenderMethod method = RenderMethod::Raycast;
    Classification classification = Classification::Pre;
    bool classificationGiven = false;  // several volumes default to post
    float earlyTermination = 0.99f;
    bool emptySpaceSkipping = true;
    bool occlusionPass = true;
    Clipping clip;

    int volumeCount() const { return 1 + static_cast<int>(moreVolumes.size()); }
    const VolumeOptions& volumeAt(int i) const {
        return i == 0 ? static_cast<const VolumeOptions&>(*this)
                      : moreVolumes[static_cast<std::size_t>(i - 1)];
    }
    VolumeOptions& volumeAt(int i) {
        return i == 0 ? static_cast<VolumeOptions&>(*this)
                      : moreVolumes[static_cast<std::size_t>(i - 1)];
    }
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

// Parses argv. Throws kdswap::Error with one line for bad flags or scene fields.
Command parseCommandLine(int argc, char** argv);

// Applies a scene JSON file's fields to `options` (relative paths resolve against the scene's
// folder). Throws kdswap::Error naming the file and field.
void applySceneFile(const std::string& path, RenderOptions& options);
// The same for a scene object already parsed (`what` names it in messages; fields absent stay
// as they are), and for one volume object (docs/scene-format.md) applied to one volume.
void applySceneJson(const nlohmann::json& scene, const std::string& what, const std::string& folder,
                    RenderOptions& options);
void applySceneVolumeJson(const nlohmann::json& volume, const std::string& what,
                          const std::string& folder, VolumeOptions& options);

// The options a session keeps when it loads a new scene (the scene decides the rest): where it
// writes (--out, --stats, --quiet), how it is driven (serve, --window, --control and theirs), and
// how the ranks hold and composite the bricks (--preview-bricks, --shared, --max-memory).
RenderOptions sessionOptions(const RenderOptions& options);

// Output path of frame `frame` of `frames`: "out.png" stays for one frame; a sequence becomes
// "out_0000.png", "out_0001.png", ...
std::string framePath(const std::string& out, int frame, int frames);

// Checks the options that need no volume: image size, output extension and folder, counts.
void validateOptions(const RenderOptions& options);

// Resolves a transfer-function name: a shipped preset ("mri", "ct") or a file path.
std::string resolvePreset(const std::string& name);

}  // namespace kdswap::host
