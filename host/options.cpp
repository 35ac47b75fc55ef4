// The checks and small parsers of the options (see options.h).
#include "host/options.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "src/json_document.h"
#include "src/log.h"
#include "src/memory_limit.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {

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

std::string folderOf(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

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
    if (!isPresetName(name)) return name;
    const char* dir = std::getenv("KDSWAP_PRESETS");
    return std::string(dir ? dir : KDSWAP_PRESET_DIR) + "/" + name + ".json";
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

void validateStyle(const RenderOptions& o) {
    const int m = o.volumeCount();
    for (int i = 0; i < m; ++i) {
        const VolumeStyle& st = o.volumes[i].style;
        const std::string which = m > 1 ? fmt("volume ", i + 1, ": ") : std::string();
        if (st.projection != Projection::Composite && st.isoCount > 0)
            throw Error(fmt(which, "isosurfaces (--iso, volume.style.isosurfaces) need the ",
                            "composite projection (--projection, volume.style.projection), not ",
                            projectionName(st.projection)));
        if (st.strokes.count > 0 && o.method != RenderMethod::Raycast)
            throw Error(fmt(which,
                            "strokes (--strokes) are blended into the rays of the ray "
                            "caster: expected --method raycast, not ",
                            methodName(o.method)));
        if (st.strokes.count > 0 && st.projection != Projection::Composite)
            throw Error(fmt(which, "strokes (--strokes) need the composite projection, not ",
                            projectionName(st.projection)));
        if (st.isoCount > 0 && o.volumes[i].label)
            throw Error(fmt(which, "isosurfaces (--iso) of a label map (--label): its values are ",
                            "categories, not a field; give the labels opacity instead"));
        if (m == 1) continue;
        // Fused projections (docs/fusion.md): one projection for all, three values a pixel.
        if (st.projection != o.first().style.projection)
            throw Error(fmt(which, "projection ", projectionName(st.projection),
                            " but volume 1's is ", projectionName(o.first().style.projection),
                            ": fused volumes are projected together; give every volume the "
                            "same --projection"));
        if (st.projection != Projection::Composite && m > 3)
            throw Error(fmt("projection ", projectionName(st.projection), ": at most 3 volumes ",
                            "are fused into one projection (one colour channel each), not ", m));
    }
    if (m > 1 && o.classificationGiven && o.classification == Classification::Pre)
        throw Error(
            "--classification pre: several volumes are fused per sample with post-"
            "classification (the default for them); drop the flag or pass post");
    // One volume takes the fused sample too when it is a label map or temporal.
    if (o.classificationGiven && o.classification == Classification::Pre &&
        (o.first().label || o.first().temporal))
        throw Error(fmt("--classification pre: a ",
                        o.first().label ? "label map" : "temporally enhanced volume",
                        " is classified per sample (post-classification, the default for it); ",
                        "drop the flag or pass post"));
}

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

}  // namespace kdswap::host
