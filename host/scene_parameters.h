// The scene-wide parameters of `kdswap render`, one row each: the counterpart of
// src/volume_parameters.h for the fields of the whole scene (docs/scene-format.md) — the
// camera, the render method and sampling, the clipping, the image, the animation, the output
// and the fusion mode. Each row gives the flag, the scene field ("render.sample_distance"),
// how the flag's text and the scene's JSON set it and how the scene writes it, whether a
// session may change it (control `set`) and its key in the viewer's state. The command line
// (host/command_line.cpp), the scene reader and writer, `set`'s check and the viewer's state
// are loops over the table. How a run is driven (--serve, --control, --window, the compositing
// switches) is not a scene's and stays with the command line.
#pragma once

#include <string>
#include <vector>

#include "src/json_fields.h"
#include "src/render_params.h"

namespace kdswap::host {

struct RenderOptions;

struct SceneParameter {
    const char* flag;  // the command line's word, "--sample-distance"; nullptr: the scene's only
    const char* key;   // the scene's field, "render.sample_distance"
    const char* help;  // the flag's help line
    // A switch takes no text: `flag` turns it on (fromText gets "on") and `offFlag`, where
    // there is one, off ("off").
    bool isSwitch = false;
    const char* offFlag = nullptr;
    bool repeatable = false;  // fromText gets every text the flag was given (--clip-plane)
    // A running session may change it (control `set`); false: fixed when the session starts.
    bool live = true;
    // The value from the flag's texts (`what` names the flag), from the scene's JSON (`what`
    // names the file and the field; `folder` resolves relative paths), and as the scene's
    // JSON (null: not written). Each throws kdswap::Error with one line.
    void (*fromText)(const std::vector<std::string>& texts, const std::string& what,
                     RenderOptions& o) = nullptr;
    void (*fromJson)(const Json& j, const std::string& what, const std::string& folder,
                     RenderOptions& o) = nullptr;
    Json (*toJson)(const RenderOptions& o) = nullptr;
    // Its key and value in the viewer's state (control `get`), from the options and the frame
    // they resolve to; nullptr: not shown.
    const char* viewer = nullptr;
    Json (*viewerJson)(const RenderOptions& o, const RenderParams& frame) = nullptr;
};

const std::vector<SceneParameter>& sceneParameters();

// The scene's section of a row's key ("render"), or "" for a top-level field ("fusion"); and
// the field within it ("sample_distance", "fusion").
std::string sceneSection(const SceneParameter& p);
std::string sceneField(const SceneParameter& p);
// The sections the table's keys name, each once, in table order.
std::vector<std::string> sceneSections();

// The table's fields of a scene object `scene` (named `path` in messages: "scene.json"),
// section by section, each section's unknown keys refused; fields absent stay as they are.
void applySceneParametersJson(const Json& scene, const std::string& path, const std::string& folder,
                              RenderOptions& o);
// The table's fields of `o`, as the scene writes them (the inverse of the reader).
Json sceneParametersJson(const RenderOptions& o);
// The viewer's state of the rows it shows.
Json viewerSceneState(const RenderOptions& o, const RenderParams& frame);

}  // namespace kdswap::host
