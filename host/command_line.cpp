// The command line (CLI11) into a Command (see command_line.h).
#include "host/command_line.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "host/scene_file.h"
#include "host/scene_parameters.h"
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
    // The scene-wide parameters' flags (host/scene_parameters.h), over what the scene said.
    void applyScene(const CLI::App* render, RenderOptions& o) const;
    // The output flags that are no scene's.
    void applyOutput(const CLI::App* render, RenderOptions& o) const;
    // How the ranks composite and what drives the session (serve, --control, --window).
    void applySession(const CLI::App* render, bool serve, RenderOptions& o) const;

    std::string volume, scene, maxMemory, dumpImages, bind, control;
    double frameTimeout = 600.0;
    int port = 8080;
    bool quiet = false, sharedFrames = true, halfMessages = false;
    bool exitWhenIdle = false, previewBricks = true, window = false;
    // Each scene parameter's texts, a row each (a switch's stay empty).
    std::vector<std::vector<std::string>> sceneTexts;
    // The flags of the first volume (those of later ones: applyLaterVolumes).
    std::optional<RawFlags> rawFlags;
    std::optional<VolumeFlags> volumeFlags;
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
    render->add_option("--scene", scene, "Scene JSON file (flags override it)");
    render->add_option("--max-memory", maxMemory,
                       "Memory a render rank may use for its brick, e.g. 4G (default: 3/4 of "
                       "physical memory shared by the node's ranks)");
    const std::vector<SceneParameter>& rows = sceneParameters();
    sceneTexts.resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const SceneParameter& p = rows[i];
        if (!p.flag) continue;
        if (p.isSwitch) {
            render->add_flag(p.flag)->description(p.help);
            if (p.offFlag) render->add_flag(p.offFlag)->description(fmt("Off: ", p.flag));
        } else if (p.repeatable) {
            render->add_option(p.flag, sceneTexts[i], p.help);
        } else {
            render->add_option(p.flag, sceneTexts[i], p.help)
                ->expected(1)
                ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
        }
    }
    // One projection: a parallel scale or a view angle.
    render->get_option("--parallel-scale")->excludes(render->get_option("--view-angle"));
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
    applyLaterVolumes(segments, o);
    applyScene(render, o);
    applyOutput(render, o);
    applySession(render, serve, o);
}

void RenderFlags::applyScene(const CLI::App* render, RenderOptions& o) const {
    const std::vector<SceneParameter>& rows = sceneParameters();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const SceneParameter& p = rows[i];
        if (!p.flag) continue;
        if (p.isSwitch) {
            if (render->count(p.flag)) p.fromText({"on"}, p.flag, o);
            if (p.offFlag && render->count(p.offFlag)) p.fromText({"off"}, p.offFlag, o);
        } else if (render->count(p.flag)) {
            p.fromText(sceneTexts[i], p.flag, o);
        }
    }
}

void RenderFlags::applyOutput(const CLI::App* render, RenderOptions& o) const {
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
    // streamlines: host/app.cpp hands it to runStreamlines (host/streamlines_command.h).
    app.add_subcommand("streamlines",
                       "Trace streamlines of a vector field across the ranks into a .vtp: "
                       "kdswap streamlines --help (docs/flow.md)")
        ->allow_extras();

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
