// The command-line flags and scene fields of the render method and the styles: method,
// classification, early termination, projection, shading and lighting, Gooch tones,
// silhouettes, gradient opacity, depth cueing, isosurfaces and clipping (docs/styles.md,
// docs/scene-format.md). Flags override the scene, field by field.
#pragma once

#include <string>
#include <vector>

#include "host/parse_helpers.h"

namespace CLI {
class App;
}

namespace kdswap::host {

struct RenderOptions;
struct VolumeOptions;

// The style flags of `kdswap render`: registered on the subcommand, applied after parsing.
class StyleFlags {
  public:
    explicit StyleFlags(CLI::App* render);
    // Applies the flags the user gave (and only those) to `options`. Throws kdswap::Error.
    void apply(const CLI::App* render, RenderOptions& options) const;

  private:
    std::string method_, classification_, projection_, shading_, lighting_, light_;
    std::string goochCool_, goochWarm_, silColor_, cueNear_, cueFar_, cueRange_, gradient_;
    std::string clipBox_;
    std::vector<std::string> isos_, clipPlanes_;
    double earlyTermination_ = 0.99, goochAlpha_ = 0, goochBeta_ = 0, silThreshold_ = 0;
    double silSharpness_ = 0, silGradient_ = 0, cueStrength_ = 0;
    bool silhouettes_ = false, depthCue_ = false, noCapping_ = false, noSkipping_ = false;
    bool occlusion_ = true;
};

// Scene "render" fields of the method: method, classification, early_termination,
// empty_space_skipping (the others are read by options.cpp).
void applySceneMethod(const Json& render, const std::string& what, RenderOptions& options);
// Scene "volume.style" object; `folder` resolves a relative gradient-opacity file.
void applySceneStyle(const Json& style, const std::string& what, const std::string& folder,
                     VolumeOptions& options);
// Scene "clip" object: {"planes": [{"point": [...], "normal": [...]}], "box": [6 numbers],
// "capping": bool}.
void applySceneClip(const Json& clip, const std::string& what, RenderOptions& options);

// Checks the ranges of every style field (one line naming the flag or field), and what
// several volumes cannot do yet together (one line naming it).
void validateStyle(const RenderOptions& options);

}  // namespace kdswap::host
