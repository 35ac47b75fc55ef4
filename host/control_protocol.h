// The control protocol (docs/control-protocol.md): line-delimited JSON commands that set the
// camera, transfer functions, styles, fusion and time of a running session, render and save;
// each command gets one JSON reply line. This file parses and checks a line into a command —
// types, ranges, sizes — without touching a session (host/control_source.h applies it), so that
// an invalid message changes nothing and the parser can be fuzzed alone.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace kdswap::host {

// A message may be this long (a transfer function's may be kMaxTableMessage), newline excluded.
constexpr std::size_t kMaxMessage = 64 * 1024;
constexpr std::size_t kMaxTableMessage = 4 * 1024 * 1024;

enum class ControlKind {
    Render,     // render a frame with the current parameters
    Save,       // write the current frame (rendered first when the parameters changed) to a file
    SaveScene,  // write the session as a scene file (host/scene_writer.h)
    LoadScene,  // replace the session by a scene: a file in the output folder, or inline
    Set,        // apply a partial scene object (camera, render, clip, image, fusion, ...)
    Volume,     // apply a partial volume object to one volume (style, transfer_function, ...)
    Camera,     // move the camera: azimuth, elevation, zoom, pan, reset, or absolute fields
    Time,       // show step `step` of every series (or of one volume)
    Get,        // report the session's state
    Quit        // end the session: every rank exits 0
};

struct ControlCommand {
    ControlKind kind = ControlKind::Get;
    nlohmann::json id;  // echoed in the reply; null when absent
    // Set, LoadScene: the scene object; Volume: the volume object; Camera: the absolute camera
    // fields.
    nlohmann::json body = nlohmann::json::object();
    int volume = -1;  // Volume, Time: 0-based (the message counts from 1); −1: every volume
    // Save: a plain file name ending in .png or .exr; SaveScene, LoadScene: in .json.
    std::string file;
    // Camera moves, applied in this order after `reset` and the absolute fields.
    bool reset = false;
    double azimuth = 0.0, elevation = 0.0, zoom = 1.0, panX = 0.0, panY = 0.0;
    int step = 0;          // Time
    bool preview = false;  // Render, Save: from the preview bricks (RenderParams::preview)
};

// Parses one line. Throws kdswap::Error with one line ("control: …") for malformed JSON, a
// message over its size, an unknown command or field, or a value of the wrong type or out of
// range; `id` gets the message's id whenever it could be read, for the error reply.
ControlCommand parseControlCommand(std::string_view line, nlohmann::json* id);

// Reply lines: {"id": …, "ok": true, …fields} and {"id": …, "ok": false, "error": "…"}.
std::string controlReply(const nlohmann::json& id, nlohmann::json fields);
std::string controlError(const nlohmann::json& id, const std::string& error);

}  // namespace kdswap::host
