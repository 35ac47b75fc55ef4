// The scene file (docs/scene-format.md) into RenderOptions: its volumes (the table's fields
// through src/volume_parameters.h, what each volume is here), fusion, camera, render, clip,
// image, animation and output. The writer is host/scene_writer.h.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "host/options.h"

namespace kdswap::host {

// Applies a scene JSON file's fields to `options` (relative paths resolve against the scene's
// folder). Throws kdswap::Error naming the file and field.
void applySceneFile(const std::string& path, RenderOptions& options);
// The same for a scene object already parsed (`what` names it in messages; fields absent stay
// as they are), and for one volume object (docs/scene-format.md) applied to one volume.
void applySceneJson(const nlohmann::json& scene, const std::string& what, const std::string& folder,
                    RenderOptions& options);
void applySceneVolumeJson(const nlohmann::json& volume, const std::string& what,
                          const std::string& folder, VolumeOptions& options);

}  // namespace kdswap::host
