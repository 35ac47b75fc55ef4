// Command line (CLI11) and scene file (nlohmann-json) parsing into RenderOptions.
#include "host/options.h"

#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "host/style_options.h"
#include "host/volume_flags.h"
#include "src/json_document.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

void parseSize(const std::string& text, const std::string& what, RenderOptions& o) {
    const auto x = text.find_first_of("xX");
    if (x == std::string::npos) throw Error(fmt(what, " '", text, "': expected WxH, e.g. 512x512"));
    o.width = parseInt(text.substr(0, x), what, "WxH with integer sizes");
    o.height = parseInt(text.substr(x + 1), what, "WxH with integer sizes");
}

BrickResolution parseBrickRes(const std::string& text, const std::string& what) {
    BrickResolution r;
    if (text == "native") return r;
    r.native = false;
    r.res = parseInt(text, what, "an integer from 2 to 2048, or 'native'");
    if (r.res < 2 || r.res > 2048)
        throw Error(fmt(what, " ", text, ": expected an integer from 2 to 2048, or 'native'"));
    return r;
}

bool parseEndian(const std::string& text, const std::string& what) {
    if (text == "little") return false;
    if (text == "big") return true;
    throw Error(fmt(what, " '", text, "': expected 'little' or 'big'"));
}

std::string folderOf(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// A 4×4 matrix written as four rows of four numbers (row-major, as printed).
glm::dmat4 matrix4(const Json& j, const std::string& what) {
    if (!j.is_array() || j.size() != 4)
        throw Error(fmt(what, ": expected 4 rows of 4 numbers, [[...], [...], [...], [...]]"));
    glm::dmat4 m(1.0);
    for (int r = 0; r < 4; ++r) {
        const Json& row = j[static_cast<std::size_t>(r)];
        if (!row.is_array() || row.size() != 4)
            throw Error(fmt(what, ": row ", r, ": expected 4 numbers"));
        for (int c = 0; c < 4; ++c)
            m[c][r] = number(row[static_cast<std::size_t>(c)], fmt(what, "[", r, "][", c, "]"));
    }
    return m;
}

void applySceneTransferFunction(const Json& t, const std::string& what, const std::string& folder,
                                VolumeOptions& v) {
    if (t.is_string()) {
        const std::string name = t.get<std::string>();
        const std::string resolved = resolvePreset(name);
        v.transferFunction = resolved == name ? sceneRelative(folder, name) : resolved;
        v.transferFunctionJson.clear();
    } else {
        v.transferFunctionJson = t.dump();
        v.transferFunctionWhat = what;
        v.transferFunction.clear();
    }
}

RawLayout sceneRaw(const Json& r, const std::string& rw) {
    checkKeys(r, rw, {"dims", "type", "spacing", "endian", "skip"});
    RawLayout layout;
    if (!r.contains("dims")) throw Error(fmt(rw, ": missing field 'dims'"));
    const glm::dvec3 d = vec3(r["dims"], rw + ".dims");
    layout.dims = glm::ivec3(d);
    if (glm::dvec3(layout.dims) != d) throw Error(fmt(rw, ".dims: expected integers"));
    if (r.contains("type"))
        layout.type = parseScalarType(string(r["type"], rw + ".type"), rw + ".type");
    if (r.contains("spacing")) layout.spacing = vec3(r["spacing"], rw + ".spacing");
    if (r.contains("endian"))
        layout.bigEndian = parseEndian(string(r["endian"], rw + ".endian"), rw + ".endian");
    if (r.contains("skip")) layout.skipBytes = integer(r["skip"], rw + ".skip");
    return layout;
}

// A volume object: "volume" (which may also give the global brick_res) or an entry of
// "volumes".
void applySceneVolume(const Json& v, const std::string& what, const std::string& folder,
                      VolumeOptions& o) {
    // The table's fields (the style, visibility, the label map, the weight, the time step,
    // temporal enhancement), then what the volume is.
    applyVolumeParametersJson(
        v, what, folder, {"path", "raw", "brick_res", "transform", "transfer_function", "series"},
        o);
    if (v.contains("series")) {
        const Json& list = v["series"];
        if (!list.is_array() || list.empty())
            throw Error(fmt(what, ".series: expected a list of files, one per time step"));
        o.series.clear();
        for (const Json& f : list)
            o.series.push_back(sceneRelative(folder, string(f, what + ".series")));
        if (!v.contains("path")) o.volume = o.series.front();
    }
    if (v.contains("path")) o.volume = sceneRelative(folder, string(v["path"], what + ".path"));
    if (v.contains("transform")) o.transform = matrix4(v["transform"], what + ".transform");
    if (v.contains("raw")) o.raw = sceneRaw(v["raw"], what + ".raw");
    if (v.contains("transfer_function"))
        applySceneTransferFunction(v["transfer_function"], what + ".transfer_function", folder, o);
}

}  // namespace

RenderOptions sessionOptions(const RenderOptions& o) {
    RenderOptions fresh;
    fresh.out = o.out;
    fresh.stats = o.stats;
    fresh.quiet = o.quiet;
    fresh.control = o.control;
    fresh.serve = o.serve;
    fresh.window = o.window;
    fresh.bind = o.bind;
    fresh.port = o.port;
    fresh.exitWhenIdle = o.exitWhenIdle;
    fresh.previewBricks = o.previewBricks;
    fresh.sharedFrames = o.sharedFrames;
    fresh.halfMessages = o.halfMessages;
    fresh.maxMemory = o.maxMemory;
    fresh.frameTimeout = o.frameTimeout;
    return fresh;
}

std::string framePath(const std::string& out, int frame, int frames) {
    if (frames <= 1) return out;
    const auto dot = out.find_last_of('.');
    const auto slash = out.find_last_of('/');
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "_%04d", frame);
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return out + suffix;
    return out.substr(0, dot) + suffix + out.substr(dot);
}

std::string resolvePreset(const std::string& name) {
    if (name.find('/') != std::string::npos || name.find('.') != std::string::npos) return name;
    const char* dir = std::getenv("KDSWAP_PRESETS");
    return std::string(dir ? dir : KDSWAP_PRESET_DIR) + "/" + name + ".json";
}

void applySceneFile(const std::string& path, RenderOptions& o) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt(path, ": cannot open scene file"));
    std::ostringstream text;
    text << in.rdbuf();
    const Json scene = parseJsonDocument(text.str(), path);
    if (!scene.is_object()) throw Error(fmt(path, ": expected a scene object"));
    applySceneJson(scene, path, folderOf(path), o);
}

void applySceneVolumeJson(const Json& v, const std::string& what, const std::string& folder,
                          VolumeOptions& o) {
    if (!v.is_object()) throw Error(fmt(what, ": expected a volume object"));
    applySceneVolume(v, what, folder, o);
}

void applySceneJson(const Json& scene, const std::string& path, const std::string& folder,
                    RenderOptions& o) {
    checkKeys(scene, path,
              {"volume", "volumes", "fusion", "transfer_function", "camera", "render", "image",
               "animation", "output", "clip"});
    if (scene.contains("volume") && scene.contains("volumes"))
        throw Error(fmt(path, ": both 'volume' and 'volumes' given: expected one"));
    if (scene.contains("volume")) {
        const Json& v = scene["volume"];
        const std::string what = path + ": volume";
        if (v.is_string()) {
            o.first().volume = sceneRelative(folder, v.get<std::string>());
        } else {
            applySceneVolume(v, what, folder, o.first());
            if (v.contains("brick_res")) {
                const Json& b = v["brick_res"];
                o.brickRes = parseBrickRes(b.is_string() ? b.get<std::string>() : b.dump(),
                                           what + ".brick_res");
            }
        }
    }
    if (scene.contains("volumes")) {
        const Json& list = scene["volumes"];
        const std::string what = path + ": volumes";
        if (!list.is_array() || list.empty() || list.size() > kMaxVolumes)
            throw Error(fmt(what, ": expected a list of 1 to ", kMaxVolumes, " volume objects"));
        // The first volume keeps what it had (a control `set` of a scene object changes only
        // the fields it gives); the others start afresh.
        o.volumes.resize(1);
        o.volumes.resize(list.size());
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string w = fmt(what, "[", i, "]");
            if (!list[i].is_object()) throw Error(fmt(w, ": expected a volume object"));
            if (!list[i].contains("path")) throw Error(fmt(w, ": missing field 'path'"));
            if (list[i].contains("brick_res"))
                throw Error(fmt(w,
                                ".brick_res: one grid serves every volume: give it as "
                                "render.brick_res"));
            applySceneVolume(list[i], w, folder, o.volumes[i]);
        }
    }
    if (scene.contains("fusion"))
        o.fusion = parseFusion(string(scene["fusion"], path + ": fusion"), path + ": fusion");
    if (scene.contains("transfer_function")) {
        const Json& t = scene["transfer_function"];
        applySceneTransferFunction(t, path + ": transfer_function", folder, o.first());
    }
    if (scene.contains("camera")) {
        const Json& c = scene["camera"];
        const std::string what = path + ": camera";
        checkKeys(c, what,
                  {"position", "focal_point", "view_up", "parallel_projection", "parallel_scale",
                   "view_angle"});
        if (c.contains("position")) {
            o.camera.position = vec3(c["position"], what + ".position");
            o.cameraGiven.position = true;
        }
        if (c.contains("focal_point")) {
            o.camera.focalPoint = vec3(c["focal_point"], what + ".focal_point");
            o.cameraGiven.focalPoint = true;
        }
        if (c.contains("view_up")) {
            o.camera.viewUp = vec3(c["view_up"], what + ".view_up");
            o.cameraGiven.viewUp = true;
        }
        if (c.contains("parallel_projection"))
            o.camera.parallelProjection =
                boolean(c["parallel_projection"], what + ".parallel_projection");
        if (c.contains("parallel_scale")) {
            o.camera.parallelScale = number(c["parallel_scale"], what + ".parallel_scale");
            o.cameraGiven.parallelScale = true;
        }
        if (c.contains("view_angle"))
            o.camera.viewAngle = number(c["view_angle"], what + ".view_angle");
    }
    if (scene.contains("render")) {
        const Json& r = scene["render"];
        const std::string what = path + ": render";
        checkKeys(r, what,
                  {"sample_distance", "opacity_unit_distance", "depth_threshold", "method",
                   "classification", "early_termination", "empty_space_skipping", "occlusion_pass",
                   "brick_res"});
        if (r.contains("brick_res")) {
            const Json& b = r["brick_res"];
            o.brickRes =
                parseBrickRes(b.is_string() ? b.get<std::string>() : b.dump(), what + ".brick_res");
        }
        applySceneMethod(r, what, o);
        if (r.contains("sample_distance"))
            o.sampleDistance = number(r["sample_distance"], what + ".sample_distance");
        if (r.contains("opacity_unit_distance"))
            o.opacityUnitDistance =
                number(r["opacity_unit_distance"], what + ".opacity_unit_distance");
        if (r.contains("depth_threshold"))
            o.depthThreshold =
                static_cast<float>(number(r["depth_threshold"], what + ".depth_threshold"));
    }
    if (scene.contains("clip")) applySceneClip(scene["clip"], path + ": clip", o);
    if (scene.contains("image")) {
        const Json& im = scene["image"];
        const std::string what = path + ": image";
        checkKeys(im, what, {"size", "background"});
        if (im.contains("size")) {
            const Json& s = im["size"];
            if (!s.is_array() || s.size() != 2)
                throw Error(fmt(what, ".size: expected [width, height]"));
            o.width = integer(s[0], what + ".size");
            o.height = integer(s[1], what + ".size");
        }
        if (im.contains("background"))
            o.background = glm::vec3(vec3(im["background"], what + ".background"));
    }
    if (scene.contains("animation")) {
        const Json& a = scene["animation"];
        const std::string what = path + ": animation";
        checkKeys(a, what, {"frames", "orbit", "time_per_frame"});
        if (a.contains("frames")) o.frames = integer(a["frames"], what + ".frames");
        if (a.contains("time_per_frame"))
            o.timePerFrame = integer(a["time_per_frame"], what + ".time_per_frame");
        if (a.contains("orbit")) o.orbitDegrees = number(a["orbit"], what + ".orbit");
    }
    if (scene.contains("output")) {
        const Json& out = scene["output"];
        const std::string what = path + ": output";
        checkKeys(out, what, {"path", "stats", "exr_pixel", "depth"});
        if (out.contains("path"))
            o.out = sceneRelative(folder, string(out["path"], what + ".path"));
        if (out.contains("stats"))
            o.stats = sceneRelative(folder, string(out["stats"], what + ".stats"));
        if (out.contains("exr_pixel")) {
            const std::string p = string(out["exr_pixel"], what + ".exr_pixel");
            if (p != "half" && p != "float")
                throw Error(fmt(what, ".exr_pixel '", p, "': expected 'half' or 'float'"));
            o.exrPixel = p == "half" ? ExrPixel::Half : ExrPixel::Float;
        }
        if (out.contains("depth")) o.depth = boolean(out["depth"], what + ".depth");
    }
}

namespace {

// An output that is one of the run's input files (the same file under any name: device and
// inode) would destroy it; refused before anything is written.
void checkOutputsAreNotInputs(const RenderOptions& o) {
    struct Input {
        std::string path, what;
    };
    std::vector<Input> inputs = {{o.sceneFile, "the scene file"}};
    for (int i = 0; i < o.volumeCount(); ++i) {
        const VolumeOptions& v = o.volumes[i];
        for (const auto& [file, what] : {std::pair{v.volume, "an input volume"},
                                         {v.transferFunction, "a transfer function"},
                                         {v.gradientOpacity, "a gradient-opacity file"},
                                         {v.labelTable, "a label table"},
                                         {v.weightFile, "a weight map"},
                                         {v.temporalOpacity, "a temporal opacity map"}})
            inputs.push_back({file, what});
        for (const std::string& step : v.series) inputs.push_back({step, "a series step"});
    }
    std::vector<std::pair<struct stat, const Input*>> files;
    for (const Input& in : inputs) {
        struct stat st {};
        if (!in.path.empty() && stat(in.path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
            files.emplace_back(st, &in);
    }
    const auto check = [&](const std::string& path, const char* flag) {
        struct stat st {};
        if (stat(path.c_str(), &st) != 0) return;
        for (const auto& [in, input] : files)
            if (in.st_dev == st.st_dev && in.st_ino == st.st_ino)
                throw Error(fmt(flag, " ", path, ": is ", input->what, " '", input->path,
                                "'; refusing to overwrite an input"));
    };
    if (files.empty()) return;
    for (int f = 0; f < o.frames; ++f) check(framePath(o.out, f, o.frames), "--out");
    if (!o.stats.empty()) check(o.stats, "--stats");
}

// The file a path names, whether or not it exists yet: an existing file by device and inode
// (so links and other spellings count), a new one by its folder's real path and its name.
std::string fileIdentity(const std::string& path) {
    struct stat st {};
    if (stat(path.c_str(), &st) == 0) return fmt("inode ", st.st_dev, ":", st.st_ino);
    std::string target = path;
    char link[4096];
    const ssize_t n = readlink(path.c_str(), link, sizeof link - 1);
    if (n > 0) {  // a link to a file not made yet: the file it will make
        link[n] = '\0';
        target = link[0] == '/' ? std::string(link) : folderOf(path) + "/" + link;
    }
    const auto slash = target.find_last_of('/');
    const std::string name = slash == std::string::npos ? target : target.substr(slash + 1);
    char* real = realpath(folderOf(target).c_str(), nullptr);
    const std::string folder = real ? real : folderOf(target);
    std::free(real);
    return "path " + folder + "/" + name;
}

// Two outputs of one run that name the same file (the statistics written over a frame) are
// refused before anything is written, as an output that is an input is.
void checkOutputsAreDistinct(const RenderOptions& o) {
    if (o.stats.empty()) return;
    const std::string stats = fileIdentity(o.stats);
    for (int f = 0; f < o.frames; ++f) {
        const std::string frame = framePath(o.out, f, o.frames);
        if (fileIdentity(frame) == stats)
            throw Error(fmt("--stats ", o.stats, ": is also the image output '", frame,
                            "' (--out); two outputs of one run cannot name the same file"));
    }
}

}  // namespace

void validateOptions(const RenderOptions& o) {
    if (o.first().volume.empty())
        throw Error(
            "--volume: missing; expected a file path or a generator "
            "(marschner-lobb[:N], sphere[:N])");
    for (int i = 1; i < o.volumeCount(); ++i)
        if (o.volumes[i].volume.empty())
            throw Error(fmt("volume ", i + 1,
                            ": missing its path (--volume FILE, or 'path' in "
                            "the scene's volumes)"));
    for (int i = 0; i < o.volumeCount(); ++i) {
        const VolumeOptions& v = o.volumes[i];
        const std::string what = fmt("volume ", i + 1, " (", v.volume, ")");
        if (v.weightBy >= 0 || !v.weightFile.empty()) {
            if (v.weightBy < 0 || v.weightBy >= o.volumeCount() || v.weightBy == i)
                throw Error(fmt(what, ": --weight-by ", v.weightBy + 1,
                                ": expected another volume's number, 1 to ", o.volumeCount()));
            if (o.fusion != Fusion::Weight)
                throw Error(fmt(what, ": --weight-by needs --fusion weight (not ",
                                fusionName(o.fusion), ")"));
        }
        if (!(v.labelOpacity >= 0.0 && v.labelOpacity <= 1.0))
            throw Error(fmt(what, ": --label-opacity ", v.labelOpacity, ": expected 0 to 1"));
        if (!v.label && (!v.labelTable.empty() || !v.labelHide.empty()))
            throw Error(fmt(what, ": a label table or hidden labels need --label"));
    }
    if (o.timePerFrame < 0 || o.timePerFrame > 100000)
        throw Error(fmt("--time-per-frame ", o.timePerFrame, ": expected 0 to 100000 steps"));
    if (o.fusion == Fusion::Channels && o.volumeCount() > 3)
        throw Error(fmt("--fusion channels: ", o.volumeCount(),
                        " volumes; expected at most 3 (red, green, blue)"));
    if (o.width < 1 || o.height < 1 || o.width > kMaxImageSize || o.height > kMaxImageSize)
        throw Error(fmt("--size ", o.width, "x", o.height, ": expected width and height in 1..",
                        kMaxImageSize));
    if (o.frames < 1 || o.frames > 100000)
        throw Error(fmt("--frames ", o.frames, ": expected an integer from 1 to 100000"));
    if (o.sampleDistance && !(*o.sampleDistance > 0.0))
        throw Error(fmt("--sample-distance ", *o.sampleDistance, ": expected a positive number"));
    if (o.opacityUnitDistance && !(*o.opacityUnitDistance > 0.0))
        throw Error(fmt("--opacity-unit-distance ", *o.opacityUnitDistance,
                        ": expected a positive number"));
    if (!(o.depthThreshold > 0.0f && o.depthThreshold <= 1.0f))
        throw Error(fmt("depth threshold ", o.depthThreshold, ": expected a number in (0, 1]"));
    for (int c = 0; c < 3; ++c)
        if (!(o.background[c] >= 0.0f && o.background[c] <= 1.0f))
            throw Error("--background: expected three numbers r,g,b in [0,1]");
    const auto dot = o.out.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : o.out.substr(dot);
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".png" && ext != ".exr")
        throw Error(fmt("--out ", o.out, ": unknown image format; expected a .png or .exr path"));
    if (o.depth && ext != ".exr") throw Error("--depth: needs an .exr output");
    validateStyle(o);
    if (!o.dumpImages.empty()) {
        struct stat dumpStat {};
        if (stat(o.dumpImages.c_str(), &dumpStat) != 0 || !S_ISDIR(dumpStat.st_mode) ||
            access(o.dumpImages.c_str(), W_OK) != 0)
            throw Error(
                fmt("--dump-images ", o.dumpImages, ": expected an existing, writable folder"));
    }
    const std::string folder = folderOf(o.out);
    struct stat st {};
    if (stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(folder.c_str(), W_OK) != 0)
        throw Error(
            fmt("--out ", o.out, ": folder '", folder, "' does not exist or is not writable"));
    checkOutputsAreNotInputs(o);
    checkOutputsAreDistinct(o);
    if (!o.stats.empty()) {
        const std::string statsFolder = folderOf(o.stats);
        if (stat(statsFolder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) ||
            access(statsFolder.c_str(), W_OK) != 0)
            throw Error(fmt("--stats ", o.stats, ": folder '", statsFolder,
                            "' does not exist or is not writable"));
    }
}

Command parseCommandLine(int argc, char** argv) {
    // `kdswap serve …` is `kdswap render …` driven from the viewer page.
    const bool serve = argc > 1 && std::string(argv[1]) == "serve";
    CLI::App app{"kdswap: distributed sort-last volume renderer", "kdswap"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "kdswap 0.1");

    // render
    CLI::App* render = app.add_subcommand("render", "Render a volume across the MPI ranks");
    std::string volume;
    std::string scene, size, position, focal, up, brickRes, background, out, stats, maxMemory;
    std::string exrPixel;
    double parallelScale = 0, viewAngle = 0, sampleDistance = 0, unitDistance = 0;
    int frames = 1;
    double orbit = 0;
    bool depth = false, quiet = false;
    render->add_option("--volume", volume,
                       "Volume file, or marschner-lobb[:N] / sphere[:N]; repeat for several "
                       "volumes, each followed by its own flags (docs/fusion.md)");
    const RawFlags rawFlags(render);
    const VolumeFlags volumeFlags(render);
    std::string fusion;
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
    int timePerFrame = 0;
    render->add_option("--time-per-frame", timePerFrame,
                       "Time steps each frame advances every series (default 0)");
    render->add_option("--out", out, "Output .png or .exr (frames get _NNNN)");
    render->add_option("--stats", stats, "Write per-phase timings as JSON");
    render->add_option("--exr-pixel", exrPixel, "EXR pixel type: half or float (default float)");
    render->add_flag("--depth", depth, "EXR: add the depth of the first opaque sample (Z)");
    render->add_flag("--quiet", quiet, "No per-frame timing lines");
    std::string dumpImages;
    bool sharedFrames = true;
    render->add_flag("--shared,!--no-shared", sharedFrames,
                     "Ranks on one node composite in a shared window (default on; off: by "
                     "messages in every round, as between nodes)");
    bool halfMessages = false;
    render->add_flag("--half-messages", halfMessages,
                     "Pixel messages between nodes (and every round with --no-shared) carry "
                     "half-float colours: half the bytes on the wire, each channel rounded once "
                     "a message (within 2^-12); frames stay float");
    render->add_option("--dump-images", dumpImages,
                       "Write each render rank's first-frame brick image to DIR (for "
                       "kdswap bench composite --from DIR)");
    std::string bind;
    int port = 8080;
    bool exitWhenIdle = false;
    render->add_option("--bind", bind, "serve: the address to listen on (default 127.0.0.1)");
    render->add_option("--port", port, "serve: the port (default 8080; 0: any free port)");
    render->add_flag("--exit-when-idle", exitWhenIdle, "serve: end when the last page closes");
    bool previewBricks = true;
    render->add_flag("--preview-bricks,!--no-preview-bricks", previewBricks,
                     "serve, --control: keep bricks at half the texels per axis for previews "
                     "(default on; 1/8 more texture memory)");
    std::string control;
    render->add_option("--control", control,
                       "Take commands (camera, transfer functions, styles, render, save) from "
                       "stdin or unix:PATH, one JSON line each, instead of rendering --frames "
                       "(docs/control-protocol.md)");
    double frameTimeout = 600.0;
    render->add_option("--frame-timeout", frameTimeout,
                       "Seconds a render rank may take to render and composite a frame before the "
                       "host names it and ends every rank (default 600; 0: no limit)");
    bool window = false;
    render->add_flag("--window", window,
                     "Open a window on the host's display (DISPLAY) and take the mouse and keys "
                     "instead of rendering --frames (docs/viewer.md)");
    const StyleFlags styleFlags(render);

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
    RenderOptions& o = command.render;
    if (!scene.empty()) {
        applySceneFile(scene, o);
        o.sceneFile = scene;
    }
    if (render->count("--max-memory")) o.maxMemory = parseByteSize(maxMemory, "--max-memory");
    if (render->count("--volume")) o.first().volume = volume, o.first().series.clear();
    RawLayout layout;
    if (rawFlags.apply(render, layout)) o.first().raw = layout;
    volumeFlags.apply(render, o.first(), "");
    if (render->count("--fusion")) o.fusion = parseFusion(fusion, "--fusion");
    // The volumes after the first: each its own flags over what the scene said of it.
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
        if (raw.apply(&volumeApp, layout)) v.raw = layout;
        flags.apply(&volumeApp, v, what);
    }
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
    styleFlags.apply(render, o);
    return command;
}

}  // namespace kdswap::host
