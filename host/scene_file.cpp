// The scene file (nlohmann-json) into RenderOptions: docs/scene-format.md, read field by field
// with one line naming the file and the field for what is wrong (see scene_file.h).
#include "host/scene_file.h"

#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "host/scene_parameters.h"
#include "src/json_document.h"
#include "src/json_fields.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

bool parseEndian(const std::string& text, const std::string& what) {
    if (text == "little") return false;
    if (text == "big") return true;
    throw Error(fmt(what, " '", text, "': expected 'little' or 'big'"));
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
    checkKeys(r, rw, {"dims", "type", "spacing", "endian", "skip", "components"});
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
    if (r.contains("components")) {
        layout.components = static_cast<int>(integer(r["components"], rw + ".components"));
        if (layout.components != 1 && layout.components != 3)
            throw Error(fmt(rw, ".components: expected 1 or 3"));
    }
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

// Scene "volume" (one volume) or "volumes" (a list).
void applySceneVolumes(const Json& scene, const std::string& path, const std::string& folder,
                       RenderOptions& o) {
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
}

}  // namespace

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
    // What the volumes are, read here; every scene-wide field is a row of the table.
    std::vector<std::string> keys = {"volume", "volumes", "transfer_function"};
    for (const std::string& section : sceneSections()) keys.push_back(section);
    for (const SceneParameter& p : sceneParameters())
        if (sceneSection(p).empty()) keys.push_back(p.key);
    checkKeys(scene, path, keys);
    if (scene.contains("volume") && scene.contains("volumes"))
        throw Error(fmt(path, ": both 'volume' and 'volumes' given: expected one"));
    applySceneVolumes(scene, path, folder, o);
    if (scene.contains("transfer_function")) {
        const Json& t = scene["transfer_function"];
        applySceneTransferFunction(t, path + ": transfer_function", folder, o.first());
    }
    applySceneParametersJson(scene, path, folder, o);
}

}  // namespace kdswap::host
