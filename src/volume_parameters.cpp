// The loops over the table of a volume's user parameters: the command line's texts, the scene's
// volume objects read and written, the viewer's state (see volume_parameters.h). The rows are
// volume_parameter_rows.cpp's.
#include "src/volume_parameters.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "src/io/volume_io.h"
#include "src/log.h"
#include "src/parse.h"

namespace kdswap {
namespace {

bool inRange(double v, const Range& r) {
    return std::isfinite(v) && (r.loClosed ? v >= r.lo : v > r.lo) &&
           (r.hiClosed ? v <= r.hi : v < r.hi);
}

float checkedReal(double v, const Range& r, const std::string& what) {
    if (!inRange(v, r)) throw Error(fmt(what, " ", v, ": expected ", r.expected));
    return static_cast<float>(v);
}

// The objects of the volume object that hold rows. A toggle is given as true/false or as the
// object: silhouettes and depth cueing hold their switch as "enabled" (an object without it is
// on); a label map and temporal enhancement are on when given as an object, off as false, and
// any of their flags turns them on.
struct Group {
    const char* key;
    bool (*isOn)(const VolumeOptions&);     // nullptr: a plain object
    void (*turn)(VolumeOptions&, bool on);  // ...
    bool enabledKey;                        // the switch is the object's "enabled"
};

const Group kGroups[] = {
    {"style", nullptr, nullptr, false},
    {"style.lighting", nullptr, nullptr, false},
    {"style.gooch", nullptr, nullptr, false},
    {"style.silhouettes", [](const VolumeOptions& v) { return v.style.silhouettes.enabled; },
     [](VolumeOptions& v, bool on) { v.style.silhouettes.enabled = on; }, true},
    {"style.depth_cue", [](const VolumeOptions& v) { return v.style.depthCue.enabled; },
     [](VolumeOptions& v, bool on) { v.style.depthCue.enabled = on; }, true},
    {"label", [](const VolumeOptions& v) { return v.label; },
     [](VolumeOptions& v, bool on) { v.label = on; }, false},
    {"temporal", [](const VolumeOptions& v) { return v.temporal; },
     [](VolumeOptions& v, bool on) { v.temporal = on; }, false},
    {"strokes", nullptr, nullptr, false},
};

// "style.gooch.alpha" → ("style.gooch", "alpha").
std::pair<std::string, std::string> splitKey(const std::string& key) {
    const auto dot = key.rfind('.');
    if (dot == std::string::npos) return {"", key};
    return {key.substr(0, dot), key.substr(dot + 1)};
}

const Group* groupOf(const std::string& key) {
    for (const Group& g : kGroups)
        if (key == g.key) return &g;
    return nullptr;
}

// The group of `path` (or the volume object itself, "") whose rows or sub-groups the flag's row
// sits in: a toggle group turned on by the row's flag.
const Group* toggleAbove(const char* key) {
    if (!key) return nullptr;
    const std::string parent = splitKey(key).first;
    const Group* g = groupOf(parent);
    return g && g->isOn && !g->enabledKey ? g : nullptr;
}

// The names directly inside the object at `path` ("" the volume object): its rows' last key
// parts and its sub-groups' names, in the table's order.
std::vector<std::string> keysAt(const std::string& path) {
    std::vector<std::string> keys;
    const auto add = [&](const std::string& k) {
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    };
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.key) continue;
        std::string key = p.key;
        while (!key.empty()) {
            const auto [parent, name] = splitKey(key);
            if (parent == path) add(name);
            key = parent;
        }
    }
    return keys;
}

// Reads the object at `path` of the volume object: checks its keys, its toggle, then its rows
// and its sub-groups. Rows are applied in the table's order.
void readGroup(const Json& object, const std::string& path, const std::string& what,
               const std::string& folder, VolumeOptions& v) {
    const Group* g = groupOf(path);
    if (g && g->isOn) {
        if (object.is_boolean()) {
            g->turn(v, object.get<bool>());
            return;
        }
        if (!g->enabledKey) {
            if (!object.is_object()) throw Error(fmt(what, ": expected true, false or an object"));
            g->turn(v, true);
        } else if (object.is_object() && !object.contains("enabled")) {
            g->turn(v, true);
        }
    }
    checkKeys(object, what, keysAt(path));
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.key || splitKey(p.key).first != path) continue;
        const std::string name = splitKey(p.key).second;
        if (!object.contains(name)) continue;
        const Json& j = object[name];
        const std::string w = what + "." + name;
        switch (p.kind) {
            case ParameterKind::Real:
                p.real(v.style) = checkedReal(number(j, w), p.range, w);
                break;
            case ParameterKind::Colour:
                p.colour(v.style) = colourOfJson(j, w);
                break;
            case ParameterKind::Switch:
                p.on(v.style) = boolean(j, w);
                break;
            case ParameterKind::Custom:
                p.fromJson(j, w, folder, v);
                break;
        }
    }
    for (const Group& sub : kGroups)
        if (splitKey(sub.key).first == path && object.contains(splitKey(sub.key).second))
            readGroup(object[splitKey(sub.key).second], sub.key,
                      what + "." + splitKey(sub.key).second, folder, v);
}

Json rowJson(const VolumeParameter& p, const VolumeOptions& v) {
    VolumeStyle& st = const_cast<VolumeStyle&>(v.style);  // the accessors only read here
    switch (p.kind) {
        case ParameterKind::Real:
            return p.real(st);
        case ParameterKind::Colour:
            return vec3Json(p.colour(st));
        case ParameterKind::Switch:
            return p.on(st);
        case ParameterKind::Custom:
            return p.toJson(v);
    }
    return nullptr;
}

}  // namespace

glm::vec3 colourOfText(const std::string& text, const std::string& what) {
    const auto v = parseNumbers(text, what, 3, "three numbers r,g,b in [0,1]");
    for (double c : v)
        if (c < 0.0 || c > 1.0) throw Error(fmt(what, " '", text, "': expected r,g,b in [0,1]"));
    return {v[0], v[1], v[2]};
}

glm::vec3 colourOfJson(const Json& j, const std::string& what) {
    const auto v = numbers(j, what, 3, "[r, g, b] in [0,1]");
    for (double c : v)
        if (c < 0.0 || c > 1.0) throw Error(fmt(what, ": expected [r, g, b] in [0,1]"));
    return {v[0], v[1], v[2]};
}

const VolumeParameter* volumeParameterOfFlag(const std::string& word) {
    const std::string name = word.substr(0, word.find('='));
    for (const VolumeParameter& p : volumeParameters())
        if (p.flag && name == p.flag) return &p;
    return nullptr;
}

void applyParameterText(const VolumeParameter& p, const std::vector<std::string>& texts,
                        const std::string& what, VolumeOptions& v) {
    const std::string w = what + p.flag;
    switch (p.kind) {
        case ParameterKind::Real:
            p.real(v.style) =
                checkedReal(parseNumber(texts.back(), w, p.range.expected), p.range, w);
            break;
        case ParameterKind::Colour:
            p.colour(v.style) = colourOfText(texts.back(), w);
            break;
        case ParameterKind::Switch:
            p.on(v.style) = true;
            break;
        case ParameterKind::Custom:
            p.fromText(texts, w, v);
            break;
    }
    if (const Group* g = toggleAbove(p.key)) g->turn(v, true);
}

void applyVolumeParametersJson(const Json& volume, const std::string& what,
                               const std::string& folder, const std::vector<std::string>& others,
                               VolumeOptions& v) {
    std::vector<std::string> keys = others;
    for (const std::string& k : keysAt(""))
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    checkKeys(volume, what, keys);
    // The volume object's own rows and groups, without checking its keys again.
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.key || !splitKey(p.key).first.empty() || !volume.contains(p.key)) continue;
        p.fromJson(volume[p.key], what + "." + p.key, folder, v);
    }
    for (const Group& g : kGroups)
        if (splitKey(g.key).first.empty() && volume.contains(g.key))
            readGroup(volume[g.key], g.key, what + "." + g.key, folder, v);
}

Json volumeParametersJson(const VolumeOptions& v) {
    Json out = Json::object();
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.key) continue;
        const Group* toggle = toggleAbove(p.key);
        if (toggle && !toggle->isOn(v)) continue;
        Json value = rowJson(p, v);
        if (value.is_null()) continue;
        out[Json::json_pointer("/" + [&] {
            std::string k = p.key;
            std::replace(k.begin(), k.end(), '.', '/');
            return k;
        }())] = value;
    }
    for (const Group& g : kGroups) {
        if (!g.isOn) continue;
        const Json::json_pointer at("/" + [&] {
            std::string k = g.key;
            std::replace(k.begin(), k.end(), '.', '/');
            return k;
        }());
        if (!g.enabledKey && !g.isOn(v))
            out[at] = false;
        else if (!g.enabledKey && !out.contains(at))
            out[at] = Json::object();
    }
    return out;
}

Json viewerStyleState(const VolumeOptions& v) {
    Json state = Json::object();
    for (const VolumeParameter& p : volumeParameters()) {
        if (!p.viewer) continue;
        state[p.viewer] = p.viewerJson ? p.viewerJson(v) : rowJson(p, v);
    }
    return state;
}

std::string sceneRelative(const std::string& sceneFolder, const std::string& path) {
    Hdf5Name hdf5;
    if (parseHdf5Name(path, &hdf5) && !hdf5.dataset.empty() && !hdf5.file.empty() &&
        hdf5.file[0] != '/')
        return fmt(sceneFolder, "/", hdf5.file, ":", hdf5.dataset);
    if (path.empty() || path[0] == '/' || path.find(':') != std::string::npos || path == "sphere" ||
        path == "marschner-lobb")
        return path;
    return sceneFolder + "/" + path;
}

std::string absolutePath(const std::string& path) {
    if (path.empty() || path[0] == '/' || path.find(':') != std::string::npos || path == "sphere" ||
        path == "marschner-lobb")
        return path;
    return std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace kdswap
