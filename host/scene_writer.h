// Writing the scene JSON that host/options.h reads: every field the options hold, so that a
// session saved from the viewer (or the control protocol's save_scene) renders the same when
// loaded with `--scene FILE`. Paths are written absolute (generator specs stay as they are);
// the camera is the one the frames use.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "host/options.h"
#include "src/camera.h"

namespace kdswap::host {

// The scene object of `options`, with `camera` as its camera (every field given).
nlohmann::json sceneJson(const RenderOptions& options, const Camera& camera);
// The scene's "camera" object for `camera` (also the control protocol's camera replies).
nlohmann::json cameraJson(const Camera& camera);

// Writes it to `path` (a temporary file renamed into place). Throws kdswap::Error naming the
// path when it cannot.
void writeSceneFile(const std::string& path, const RenderOptions& options, const Camera& camera);

}  // namespace kdswap::host
