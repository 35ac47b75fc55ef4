// The command-line flags and scene fields of the render method and the clipping, the scene's
// for every volume: method, classification, early termination, empty-space skipping, the
// occlusion pass, clip planes and box (docs/styles.md, docs/scene-format.md); each volume's
// style is in the parameter table (src/volume_parameters.h). Flags override the scene, field by
// field.
#pragma once

#include <string>
#include <vector>

#include "src/json_fields.h"

namespace CLI {
class App;
}

namespace kdswap::host {

struct RenderOptions;

// The method and clipping flags of `kdswap render`: registered on the subcommand, applied
// after parsing.
class StyleFlags {
  public:
    explicit StyleFlags(CLI::App* render);
    // Applies the flags the user gave (and only those) to `options`. Throws kdswap::Error.
    void apply(const CLI::App* render, RenderOptions& options) const;

  private:
    std::string method_, classification_, clipBox_;
    std::vector<std::string> clipPlanes_;
    double earlyTermination_ = 0.99;
    bool noCapping_ = false, noSkipping_ = false, occlusion_ = true;
};

// Scene "render" fields of the method: method, classification, early_termination,
// empty_space_skipping (the others are read by options.cpp).
void applySceneMethod(const Json& render, const std::string& what, RenderOptions& options);
// Scene "clip" object: {"planes": [{"point": [...], "normal": [...]}], "box": [6 numbers],
// "capping": bool}.
void applySceneClip(const Json& clip, const std::string& what, RenderOptions& options);

}  // namespace kdswap::host
