// The command line (CLI11) into a Command (see command_line.h).
#include "host/command_line.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "host/scene_file.h"
#include "host/style_options.h"
#include "host/volume_flags.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/parse.h"

namespace kdswap::host {
namespace {

// The flags of `kdswap render` (and serve): registered on the subcommand, applied after parsing
// over what the scene file (--scene) said, field by field.
class RenderFlags {
  public:
    explicit RenderFlags(CLI::App* render);
    // `segments`: the words of each volume after the first (host/volume_flags.h). Throws
    // kdswap::Error naming the flag.
    void apply(const CLI::App* render, bool serve,
               const std::vector<std::vector<std::string>>& segments, RenderOptions& o) const;

  private:
    // The camera, the sampling, the image and the animation.
    void applyView(const CLI::App* render, RenderOptions& o) const;
    // Where the frames go.
    void applyOutput(const CLI::App* render, RenderOptions& o) const;
    // How the ranks composite and what drives the session (serve, --control, --window).
    void applySession(const CLI::App* render, bool serve, RenderOptions& o) const;

    std::string volume, fusion, scene, size, position, focal, up, brickRes, background, out;
    std::string stats, maxMemory, exrPixel, dumpImages, bind, control;
    double parallelScale = 0, viewAngle = 0, sampleDistance = 0, unitDistance = 0, orbit = 0;
    double frameTimeout = 600.0;
    int frames = 1, timePerFrame = 0, port = 8080;
    bool depth = false, quiet = false, sharedFrames = true, halfMessages = false;
    bool exitWhenIdle = false, previewBricks = true, window = false;
    // The flags of the first volume (those of later ones: applyLaterVolumes) and of the method.
    std::optional<RawFlags> rawFlags;
    std::optional<VolumeFlags> volumeFlags;
    std::optional<StyleFlags> styleFlags;
};

// The volumes after the first: each its own flags over what the scene said of it.
void applyLaterVolumes(const std::vector<std::vector<std::string>>& segments, RenderOptions& o) {
    for (std::size_t k = 1; k < segments.size(); ++k) {
        const std::string what = fmt("volume ", k + 1, ": ");
        CLI::App volumeApp{"one volume of kdswap render", "kdswap render --volume"};
        std::string path;
        volumeApp.add_option("--volume", path)->required();
        const RawFlags raw(&volumeApp);
        const VolumeFlags flags(&volumeApp);
        std::vector<std::string> volumeWords(segments[k].rbegin(), segments[k].rend());
        try {
            volumeApp.parse(volumeWords);
        } catch (const CLI::ParseError& e) {
            throw Error(fmt(what, e.what(), " (see kdswap render --help)"));
        }
        if (o.volumes.size() < k + 1) o.volumes.resize(k + 1);
        VolumeOptions& v = o.volumes[k];
        v.volume = path;
        v.series.clear();
        RawLayout layout;
        if (raw.apply(&volumeApp, layout)) v.raw = layout;
        flags.apply(&volumeApp, v, what);
    }
}

RenderFlags::RenderFlags(CLI::App* render) {
    render->add_option("--volume", volume,
                       "Volume file, or marschner-lobb[:N] / sphere[:N]; repeat for several "
                       "volumes, each followed by its own flags (docs/fusion.md)");
    rawFlags.emplace(render);
    volumeFlags.emplace(render);
    render->add_option("--fusion", fusion,
                       "How several volumes combine: alternate, intermix (default), weight, "
                       "channels or priority");
    render->add_option("--scene", scene, "Scene JSON file (flags override it)");
    render->add_option("--max-memory", maxMemory,
                       "Memory a render rank may use for its brick, e.g. 4G (default: 3/4 of "
                       "physical memory shared by the node's ranks)");
    render->add_option("--size", size, "Image size WxH (default 512x512)");
    render->add_option("--camera-position", position, "Camera position x,y,z");
    render->add_option("--camera-focal-point", focal, "Camera focal point x,y,z");
    render->add_option("--camera-view-up", up, "Camera view up x,y,z");
    auto* scaleOpt = render->add_option("--parallel-scale", parallelScale,
                                        "Orthographic half-height (selects parallel projection)");
    auto* angleOpt = render->add_option("--view-angle", viewAngle,
                                        "Perspective vertical view angle, degrees (default 30)");
    scaleOpt->excludes(angleOpt);
    render->add_option("--sample-distance", sampleDistance,
                       "World distance between slices (default: smallest spacing)");
    render->add_option("--opacity-unit-distance", unitDistance,
                       "Scalar opacity unit distance (default: mean spacing)");
    render->add_option("--brick-res", brickRes, "Samples per brick axis, or native (default 256)");
    render->add_option("--background", background, "Background r,g,b in [0,1] (PNG)");
    render->add_option("--frames", frames, "Frames to render (default 1)");
    render->add_option("--orbit", orbit, "Total azimuth in degrees over the frames");
    render->add_option("--time-per-frame", timePerFrame,
                       "Time steps each frame advances every series (default 0)");
    render->add_option("--out", out, "Output .png or .exr (frames get _NNNN)");
    render->add_option("--stats", stats, "Write per-phase timings as JSON");
    render->add_option("--exr-pixel", exrPixel, "EXR pixel type: half or float (default float)");
    render->add_flag("--depth", depth, "EXR: add the depth of the first opaque sample (Z)");
    render->add_flag("--quiet", quiet, "No per-frame timing lines");
    render->add_flag("--shared,!--no-shared", sharedFrames,
                     "Ranks on one node composite in a shared window (default on; off: by "
                     "messages in every round, as between nodes)");
    render->add_flag("--half-messages", halfMessages,
                     "Pixel messages between nodes (and every round with --no-shared) carry "
                     "half-float colours: half the bytes on the wire, each channel rounded once "
                     "a message (within 2^-12); frames stay float");
    render->add_option("--dump-images", dumpImages,
                       "Write each render rank's first-frame brick image to DIR (for "
                       "kdswap bench composite --from DIR)");
    render->add_option("--bind", bind, "serve: the address to listen on (default 127.0.0.1)");
    render->add_option("--port", port, "serve: the port (default 8080; 0: any free port)");
    render->add_flag("--exit-when-idle", exitWhenIdle, "serve: end when the last page closes");
    render->add_flag("--preview-bricks,!--no-preview-bricks", previewBricks,
                     "serve, --control: keep bricks at half the texels per axis for previews "
                     "(default on; 1/8 more texture memory)");
    render->add_option("--control", control,
                       "Take commands (camera, transfer functions, styles, render, save) from "
                       "stdin or unix:PATH, one JSON line each, instead of rendering --frames "
                       "(docs/control-protocol.md)");
    render->add_option("--frame-timeout", frameTimeout,
                       "Seconds a render rank may take to render and composite a frame before the "
                       "host names it and ends every rank (default 600; 0: no limit)");
    render->add_flag("--window", window,
                     "Open a window on the host's display (DISPLAY) and take the mouse and keys "
                     "instead of rendering --frames (docs/viewer.md)");
    styleFlags.emplace(render);
}

void RenderFlags::apply(const CLI::App* render, bool serve,
                        const std::vector<std::vector<std::string>>& segments,
                        RenderOptions& o) const {
    if (!scene.empty()) {
        applySceneFile(scene, o);
        o.sceneFile = scene;
    }
    if (render->count("--max-memory")) o.maxMemory = parseByteSize(maxMemory, "--max-memory");
    if (render->count("--volume")) o.first().volume = volume, o.first().series.clear();
    RawLayout layout;
    if (rawFlags->apply(render, layout)) o.first().raw = layout;
    volumeFlags->apply(render, o.first(), "");
    if (render->count("--fusion")) o.fusion = parseFusion(fusion, "--fusion");
    applyLaterVolumes(segments, o);
    applyView(render, o);
    applyOutput(render, o);
    applySession(render, serve, o);
    styleFlags->apply(render, o);
}

void RenderFlags::applyView(const CLI::App* render, RenderOptions& o) const {
    if (render->count("--size")) parseSize(size, "--size", o);
    if (render->count("--camera-position")) {
        o.camera.position = parseVec3(position, "--camera-position");
        o.cameraGiven.position = true;
    }
    if (render->count("--camera-focal-point")) {
        o.camera.focalPoint = parseVec3(focal, "--camera-focal-point");
        o.cameraGiven.focalPoint = true;
    }
    if (render->count("--camera-view-up")) {
        o.camera.viewUp = parseVec3(up, "--camera-view-up");
        o.cameraGiven.viewUp = true;
    }
    if (render->count("--parallel-scale")) {
        o.camera.parallelProjection = true;
        o.camera.parallelScale = parallelScale;
        o.cameraGiven.parallelScale = true;
    }
    if (render->count("--view-angle")) {
        o.camera.parallelProjection = false;
        o.camera.viewAngle = viewAngle;
    }
    if (render->count("--sample-distance")) o.sampleDistance = sampleDistance;
    if (render->count("--opacity-unit-distance")) o.opacityUnitDistance = unitDistance;
    if (render->count("--brick-res")) o.brickRes = parseBrickRes(brickRes, "--brick-res");
    if (render->count("--background")) {
        const auto b = parseNumbers(background, "--background", 3, "three numbers r,g,b in [0,1]");
        o.background = glm::vec3(b[0], b[1], b[2]);
    }
    if (render->count("--frames")) o.frames = frames;
    if (render->count("--orbit")) o.orbitDegrees = orbit;
    if (render->count("--time-per-frame")) o.timePerFrame = timePerFrame;
}

void RenderFlags::applyOutput(const CLI::App* render, RenderOptions& o) const {
    if (render->count("--out")) o.out = out;
    if (render->count("--stats")) o.stats = stats;
    if (render->count("--exr-pixel")) {
        if (exrPixel != "half" && exrPixel != "float")
            throw Error(fmt("--exr-pixel '", exrPixel, "': expected 'half' or 'float'"));
        o.exrPixel = exrPixel == "half" ? ExrPixel::Half : ExrPixel::Float;
    }
    if (depth) o.depth = true;
    o.quiet = quiet;
    if (render->count("--dump-images")) o.dumpImages = dumpImages;
}

void RenderFlags::applySession(const CLI::App* render, bool serve, RenderOptions& o) const {
    o.sharedFrames = sharedFrames;
    o.halfMessages = halfMessages;
    o.previewBricks = previewBricks;
    if (!(frameTimeout >= 0 && frameTimeout <= 1e6))
        throw Error(fmt("--frame-timeout ", frameTimeout, ": expected 0 to 1e6 seconds"));
    o.frameTimeout = frameTimeout;
    for (const char* flag : {"--bind", "--port", "--exit-when-idle"})
        if (!serve && render->count(flag)) throw Error(fmt(flag, ": only with kdswap serve"));
    if (serve) {
        if (render->count("--control"))
            throw Error("--control: kdswap serve takes its commands from the page");
        if (port < 0 || port > 65535) throw Error(fmt("--port ", port, ": expected 0 to 65535"));
        o.serve = true;
        if (render->count("--bind")) o.bind = bind;
        o.port = port;
        o.exitWhenIdle = exitWhenIdle;
    }
    if (render->count("--control")) {
        if (control != "stdin" && !(control.rfind("unix:", 0) == 0 && control.size() > 5))
            throw Error(fmt("--control '", control, "': expected 'stdin' or 'unix:PATH'"));
        o.control = control;
    }
    if (window) {
        if (serve) throw Error("--window: kdswap serve shows its frames in the browser");
        if (render->count("--control"))
            throw Error(
                "--window: the window takes its commands from the mouse and keys, not "
                "--control");
        const char* display = std::getenv("DISPLAY");
        if (!display || !*display)
            throw Error(
                "--window: DISPLAY is not set (no display to open a window on; on a "
                "remote host use kdswap serve and a browser: docs/viewer.md)");
        o.window = true;
    }
}

}  // namespace

Command parseCommandLine(int argc, char** argv) {
    // `kdswap serve …` is `kdswap render …` driven from the viewer page.
    const bool serve = argc > 1 && std::string(argv[1]) == "serve";
    CLI::App app{"kdswap: distributed sort-last volume renderer", "kdswap"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "kdswap 0.1");

    // render
    CLI::App* render = app.add_subcommand("render", "Render a volume across the MPI ranks");
    RenderFlags renderFlags(render);

    // serve: parsed as render (above); listed so that `kdswap --help` shows it.
    app.add_subcommand("serve",
                       "Serve the interactive viewer: kdswap serve [--port N] [--bind ADDRESS] "
                       "[--exit-when-idle] [render options] (docs/viewer.md)")
        ->allow_extras();
    // bench: host/app.cpp hands `kdswap bench ...` to runBench before this parser; listed
    // here so that `kdswap --help` shows it.
    app.add_subcommand("bench", "Benchmarks: kdswap bench composite --help")->allow_extras();

    // info
    CLI::App* info =
        app.add_subcommand("info", "Print a volume's dims, type, spacing, origin, range");
    std::string infoPath;
    info->add_option("path", infoPath, "Volume file or generator")->required();
    const RawFlags infoRaw(info);

    // compare
    CLI::App* compare = app.add_subcommand(
        "compare", "PSNR, largest difference and differing pixels of two images (PNG or EXR)");
    CompareOptions compareOptions;
    compare->add_option("a", compareOptions.a, "First image")->required();
    compare->add_option("b", compareOptions.b, "Second image, of the same size")->required();
    compare->add_option("--threshold", compareOptions.threshold,
                        "Count pixels differing by more than this in some channel (0.01)");
    compare->add_option("--diff", compareOptions.diff, "Write |a - b| x gain to this PNG");
    compare->add_option("--diff-gain", compareOptions.diffGain, "Gain of --diff (10)");

    // generate
    CLI::App* generate = app.add_subcommand(
        "generate",
        "Write a generated volume (marschner-lobb:N, sphere:N) to a raw, NIfTI or HDF5 file");
    GenerateOptions generateOptions;
    generate->add_option("spec", generateOptions.spec, "Generator, as --volume takes it")
        ->required();
    generate
        ->add_option(
            "out", generateOptions.out,
            "Output: .raw (any other name), .nii, .nii.gz, .h5[:/dataset] (chunked 64^3, deflated)")
        ->required();
    generate->add_option("--type", generateOptions.type,
                         "Stored type: f32 (default), f64, u8 or u16 (v·255, v·65535)");

    // `render`'s words split by volume (host/volume_flags.h); the first list is parsed here.
    std::vector<std::vector<std::string>> segments(1);
    std::vector<std::string> words;
    for (int i = 1; i < argc; ++i) words.emplace_back(argv[i]);
    if (serve) words[0] = "render";
    if (words.size() > 1 && words[0] == "render") {
        segments = splitVolumes(std::vector<std::string>(words.begin() + 1, words.end()));
        words.assign(1, "render");
        words.insert(words.end(), segments[0].begin(), segments[0].end());
        if (segments.size() > static_cast<std::size_t>(kMaxVolumes))
            throw Error(
                fmt("--volume: ", segments.size(), " volumes; expected at most ", kMaxVolumes));
    }
    Command command;
    try {
        app.parse(std::vector<std::string>(words.rbegin(), words.rend()));
    } catch (const CLI::CallForHelp&) {
        command.exitMessage = app.help();
        return command;
    } catch (const CLI::CallForAllHelp&) {
        command.exitMessage = app.help("", CLI::AppFormatMode::All);
        return command;
    } catch (const CLI::CallForVersion&) {
        command.exitMessage = "kdswap 0.1";
        return command;
    } catch (const CLI::ParseError& e) {
        throw Error(fmt(e.what(), " (see kdswap --help)"));
    }

    if (compare->parsed()) {
        if (!(compareOptions.threshold >= 0.0))
            throw Error(fmt("--threshold ", compareOptions.threshold, ": expected a number ≥ 0"));
        if (!(compareOptions.diffGain > 0.0))
            throw Error(
                fmt("--diff-gain ", compareOptions.diffGain, ": expected a positive number"));
        command.kind = CommandKind::Compare;
        command.compare = compareOptions;
        return command;
    }
    if (generate->parsed()) {
        command.kind = CommandKind::Generate;
        command.generate = generateOptions;
        return command;
    }
    if (info->parsed()) {
        command.kind = CommandKind::Info;
        command.info.volume = infoPath;
        RawLayout layout;
        if (infoRaw.apply(info, layout)) command.info.raw = layout;
        return command;
    }

    command.kind = CommandKind::Render;
    renderFlags.apply(render, serve, segments, command.render);
    return command;
}

}  // namespace kdswap::host
