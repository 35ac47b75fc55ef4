// Parsing and checking control messages (see control_protocol.h).
#include "host/control_protocol.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "host/scene_parameters.h"
#include "src/json_document.h"
#include "src/json_fields.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/render_style.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

// A finite number within [lo, hi].
double bounded(const Json& j, const std::string& what, double lo, double hi) {
    const double v = number(j, what);
    if (!(v >= lo && v <= hi))
        throw Error(fmt(what, " ", v, ": expected a number in [", lo, ", ", hi, "]"));
    return v;
}

// Keys a message's object may hold; those a running session cannot change get their reason.
void checkSessionKeys(const Json& object, const std::string& what,
                      const std::vector<std::string>& allowed,
                      const std::vector<std::string>& fixed) {
    for (const std::string& key : fixed)
        if (object.contains(key))
            throw Error(fmt(what, ".", key,
                            ": fixed when the session starts (the render ranks hold ",
                            "the data); start a new session to change it"));
    checkKeys(object, what, allowed);
}

// The first part of a dotted key: "style" of "style.gooch.alpha".
std::string head(const char* key) {
    const std::string k = key;
    return k.substr(0, k.find('.'));
}

void addOnce(std::vector<std::string>& list, const std::string& key) {
    for (const std::string& k : list)
        if (k == key) return;
    list.push_back(key);
}

// save, save_scene, load_scene with a file: a plain name in the output folder.
void parseFileCommand(const Json& m, const std::string& cmd, const std::string& what,
                      ControlCommand& c) {
    if (cmd == "save")
        checkKeys(m, what, {"cmd", "id", "file", "preview"});
    else
        checkKeys(m, what, {"cmd", "id", "file"});
    if (!m.contains("file"))
        throw Error(fmt(
            what, cmd == "load_scene" ? ": expected 'file' or 'scene'" : ": missing field 'file'"));
    const bool scene = cmd != "save";
    c.kind = cmd == "save"         ? ControlKind::Save
             : cmd == "save_scene" ? ControlKind::SaveScene
                                   : ControlKind::LoadScene;
    c.file = string(m["file"], what + ".file");
    // A plain name, in the output folder: nothing that climbs or hides.
    bool plain = !c.file.empty() && c.file.size() <= 128 && c.file[0] != '.';
    for (char ch : c.file)
        plain = plain && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' ||
                          ch == '-');
    const auto ends = [&](const char* ext) {
        const std::string e(ext);
        return c.file.size() > e.size() &&
               c.file.compare(c.file.size() - e.size(), e.size(), e) == 0;
    };
    const bool extension = scene ? ends(".json") : ends(".png") || ends(".exr");
    if (!plain || !extension)
        throw Error(fmt(what, ".file '", c.file, "': expected a plain file name of letters, ",
                        "digits, '.', '_' and '-' ending in ", scene ? ".json" : ".png or .exr",
                        " (it is in the output folder)"));
}

// set: scene fields to change.
void parseSet(const Json& m, const std::string& /*cmd*/, const std::string& what,
              ControlCommand& c) {
    checkKeys(m, what, {"cmd", "id", "scene"});
    if (!m.contains("scene") || !m["scene"].is_object())
        throw Error(fmt(what, ": expected \"scene\": {…} with the scene fields to change"));
    c.kind = ControlKind::Set;
    c.body = m["scene"];
    // The scene-wide table's sections a session may change (host/scene_parameters.h), and the
    // transfer function; what the volumes are is fixed, as are the sections of fixed rows.
    std::vector<std::string> allowed = {"transfer_function"}, fixed = {"volume", "volumes"};
    for (const SceneParameter& p : sceneParameters())
        if (p.live) addOnce(allowed, head(p.key));
    for (const SceneParameter& p : sceneParameters())
        if (!p.live && std::find(allowed.begin(), allowed.end(), head(p.key)) == allowed.end())
            addOnce(fixed, head(p.key));
    checkSessionKeys(c.body, what + ".scene", allowed, fixed);
    // A fixed row in a section a session may change.
    for (const SceneParameter& p : sceneParameters()) {
        const std::string section = sceneSection(p);
        if (p.live || section.empty() || !c.body.contains(section) ||
            !c.body[section].is_object() || !c.body[section].contains(sceneField(p)))
            continue;
        throw Error(fmt(what, ".scene.", p.key, ": fixed when the session starts (the ",
                        "render ranks hold the data); start a new session to change it"));
    }
}

// volume: one volume's fields to change.
void parseVolume(const Json& m, const std::string& /*cmd*/, const std::string& what,
                 ControlCommand& c) {
    checkKeys(m, what, {"cmd", "id", "volume", "set"});
    if (!m.contains("volume") || !m.contains("set") || !m["set"].is_object())
        throw Error(fmt(what, ": expected \"volume\": N (from 1) and \"set\": {…}"));
    c.kind = ControlKind::Volume;
    c.volume = static_cast<int>(bounded(m["volume"], what + ".volume", 1, kMaxVolumes)) - 1;
    if (!m["volume"].is_number_integer())
        throw Error(fmt(what, ".volume: expected an integer from 1"));
    c.body = m["set"];
    // The per-volume table's fields (src/volume_parameters.h) and the transfer function; what
    // the volume is, and the rows fixed when the session starts, are not.
    std::vector<std::string> allowed = {"transfer_function"};
    std::vector<std::string> fixed = {"path", "raw", "transform", "series", "brick_res"};
    for (const VolumeParameter& p : volumeParameters())
        if (p.key) addOnce(p.live ? allowed : fixed, head(p.key));
    checkSessionKeys(c.body, what + ".set", allowed, fixed);
}

// camera: orbit, zoom, pan, or camera fields.
void parseCamera(const Json& m, const std::string& /*cmd*/, const std::string& what,
                 ControlCommand& c) {
    checkKeys(m, what,
              {"cmd", "id", "reset", "azimuth", "elevation", "zoom", "pan", "position",
               "focal_point", "view_up", "view_angle", "parallel_projection", "parallel_scale"});
    c.kind = ControlKind::Camera;
    if (m.contains("reset")) c.reset = boolean(m["reset"], what + ".reset");
    if (m.contains("azimuth")) c.azimuth = bounded(m["azimuth"], what + ".azimuth", -360, 360);
    if (m.contains("elevation"))
        c.elevation = bounded(m["elevation"], what + ".elevation", -360, 360);
    if (m.contains("zoom")) c.zoom = bounded(m["zoom"], what + ".zoom", 1e-3, 1e3);
    if (m.contains("pan")) {
        const auto p = numbers(m["pan"], what + ".pan", 2, "[dx, dy]");
        for (double v : p)
            if (!(std::abs(v) <= 100))
                throw Error(fmt(what, ".pan: expected [dx, dy] within ±100 view half-heights"));
        c.panX = p[0], c.panY = p[1];
    }
    for (const char* key : {"position", "focal_point", "view_up", "view_angle",
                            "parallel_projection", "parallel_scale"})
        if (m.contains(key)) c.body[key] = m[key];
    if (c.body.contains("view_angle"))
        bounded(c.body["view_angle"], what + ".view_angle", 1e-3, 179);
    if (c.body.contains("parallel_scale"))
        bounded(c.body["parallel_scale"], what + ".parallel_scale", 1e-9, 1e12);
}

// time: the step of one volume or of every series.
void parseTime(const Json& m, const std::string& /*cmd*/, const std::string& what,
               ControlCommand& c) {
    checkKeys(m, what, {"cmd", "id", "step", "volume"});
    if (!m.contains("step")) throw Error(fmt(what, ": missing field 'step'"));
    c.kind = ControlKind::Time;
    c.step = integer(m["step"], what + ".step");
    if (c.step < 0) throw Error(fmt(what, ".step ", c.step, ": expected a step from 0"));
    if (m.contains("volume")) {
        c.volume = integer(m["volume"], what + ".volume") - 1;
        if (c.volume < 0 || c.volume >= kMaxVolumes)
            throw Error(fmt(what, ".volume: expected 1 to ", kMaxVolumes));
    }
}

}  // namespace

ControlCommand parseControlCommand(std::string_view line, Json* id) {
    *id = nullptr;
    if (line.size() > kMaxTableMessage)
        throw Error(fmt("control: message of ", line.size(), " bytes: expected at most ",
                        kMaxTableMessage));
    const Json m = parseJsonDocument(std::string(line), "control");
    if (!m.is_object()) throw Error("control: expected a JSON object {\"cmd\": …}");
    if (m.contains("id")) {
        const Json& i = m["id"];
        if (!(i.is_string() || i.is_number_integer() || i.is_null()) ||
            (i.is_string() && i.get<std::string>().size() > 256))
            throw Error("control: id: expected an integer or a string of at most 256 bytes");
        *id = i;
    }
    if (!m.contains("cmd")) throw Error("control: missing field 'cmd'");
    const std::string cmd = string(m["cmd"], "control: cmd");
    const std::string what = "control: " + cmd;
    // Only a transfer function may make a message long.
    // A message that carries tables (a transfer function, or a whole scene) may be longer.
    const char* holder = cmd == "set" ? "scene" : cmd == "volume" ? "set" : nullptr;
    const bool tables = cmd == "load_scene"
                            ? m.contains("scene")
                            : holder && m.contains(holder) && m[holder].is_object() &&
                                  m[holder].contains("transfer_function");
    if (line.size() > kMaxMessage && !tables)
        throw Error(fmt(what, ": message of ", line.size(), " bytes: expected at most ",
                        kMaxMessage, " (", kMaxTableMessage, " with a transfer function)"));
    ControlCommand c;
    c.id = *id;
    if (cmd == "render") {
        checkKeys(m, what, {"cmd", "id", "preview"});
        c.kind = ControlKind::Render;
    } else if (cmd == "get" || cmd == "quit") {
        checkKeys(m, what, {"cmd", "id"});
        c.kind = cmd == "get" ? ControlKind::Get : ControlKind::Quit;
    } else if (cmd == "load_scene" && m.contains("scene")) {
        checkKeys(m, what, {"cmd", "id", "scene"});
        if (!m["scene"].is_object())
            throw Error(fmt(what, ".scene: expected a scene object (docs/scene-format.md)"));
        c.kind = ControlKind::LoadScene;
        c.body = m["scene"];
    } else if (cmd == "save" || cmd == "save_scene" || cmd == "load_scene") {
        parseFileCommand(m, cmd, what, c);
    } else if (cmd == "set") {
        parseSet(m, cmd, what, c);
    } else if (cmd == "volume") {
        parseVolume(m, cmd, what, c);
    } else if (cmd == "camera") {
        parseCamera(m, cmd, what, c);
    } else if (cmd == "time") {
        parseTime(m, cmd, what, c);
    } else {
        throw Error(fmt("control: cmd '", cmd,
                        "': expected render, save, save_scene, load_scene, set, ",
                        "volume, camera, time, get or quit"));
    }
    // render and save: from the preview bricks (the ranks keep them in interactive sessions).
    if (m.contains("preview")) c.preview = boolean(m["preview"], what + ".preview");
    return c;
}

std::string controlReply(const Json& id, Json fields) {
    Json reply = {{"id", id}, {"ok", true}};
    for (auto& [key, value] : fields.items()) reply[key] = value;
    return reply.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string controlError(const Json& id, const std::string& error) {
    const Json reply = {{"id", id}, {"ok", false}, {"error", error}};
    return reply.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace kdswap::host
