// The user parameters of one volume, one row each: how it is drawn (the style of
// docs/styles.md), whether it is shown, a label map's table, temporal enhancement, the time step
// and the weight map. A row names the flag, the field of the scene's volume object, the check,
// the help line, the viewer's key and the shaders' uniform; the command line (host/volume_flags),
// the scene reader and writer (host/options, host/scene_writer), the control protocol's `volume`
// command (which applies a volume object), the viewer's state and the style uniforms of the
// render ranks (node/style_uniforms) are loops over the table. What the volume *is* (its path,
// raw layout, placement, transfer function, series) is read apart, by host/options.cpp.
//
// A new value of the style is its field in src/render_style.h, its row in volume_parameters.cpp,
// its use in node/shaders/ (as styles[i].<uniform>) and in src/reference_render.cpp.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "src/json_fields.h"
#include "src/volume_options.h"

namespace kdswap {

// What a parameter's value is, and so how it is spelled on the command line and in the scene.
enum class ParameterKind {
    Real,    // one number within the row's range: --gooch-alpha 0.3, "alpha": 0.3
    Colour,  // r,g,b in [0, 1]: --gooch-cool 0,0,0.5, "cool": [0, 0, 0.5]
    Switch,  // on when the flag is given: --silhouettes, "enabled": true
    Custom,  // its own forms: the row's functions
};

// The values a Real accepts: lo < v (lo ≤ v when closed) and v < hi (v ≤ hi when closed).
struct Range {
    double lo;
    double hi;
    bool loClosed;
    bool hiClosed;
    const char* expected;  // "a number ≥ 0", for the message
};

struct VolumeParameter {
    const char* flag;  // the command line's word, "--gooch-alpha"; nullptr: the scene's only
    const char* key;   // the field of the scene's volume object, "style.gooch.alpha"
    const char* help;  // the flag's help line
    ParameterKind kind;
    // Real, Colour, Switch: the field of the volume's style it sets.
    float& (*real)(VolumeStyle&) = nullptr;
    glm::vec3& (*colour)(VolumeStyle&) = nullptr;
    bool& (*on)(VolumeStyle&) = nullptr;
    Range range{};
    // The member of the shaders' per-volume `VolumeStyle` struct that carries it (Real and
    // Colour rows of the style; node/style_uniforms.cpp declares and binds it); nullptr: none.
    const char* uniform = nullptr;
    // Its key in the viewer's style state (the control protocol's `state`); nullptr: not shown.
    const char* viewer = nullptr;
    bool repeatable = false;  // the flag may be given several times (--iso)
    // A running session may change it (control `volume`); false: fixed when the session starts.
    bool live = true;
    bool takesValue = true;  // false for a flag that is a switch (Switch, --label)
    // Custom: the value from the flag's texts (one each time it is given), from the scene's JSON
    // (`folder` resolves relative paths), and as the scene's JSON (null: not written).
    void (*fromText)(const std::vector<std::string>& texts, const std::string& what,
                     VolumeOptions& v) = nullptr;
    void (*fromJson)(const Json& j, const std::string& what, const std::string& folder,
                     VolumeOptions& v) = nullptr;
    Json (*toJson)(const VolumeOptions& v) = nullptr;
    // Its value in the viewer's state where that differs from the scene's (nullptr: the same).
    Json (*viewerJson)(const VolumeOptions& v) = nullptr;
};

const std::vector<VolumeParameter>& volumeParameters();

// The row of a flag ("--gooch-alpha", or "--gooch-alpha=0.3"), or null.
const VolumeParameter* volumeParameterOfFlag(const std::string& word);

// Sets the row's value from the texts its flag was given (`what`: "" or "volume 2: ", before
// the flag in messages; a switch takes no text). Throws kdswap::Error naming the flag.
void applyParameterText(const VolumeParameter& p, const std::vector<std::string>& texts,
                        const std::string& what, VolumeOptions& v);

// The table's fields of a scene volume object `volume` (named `what` in messages; fields absent
// stay as they are; the object's other fields are the caller's, `others`, for the check of
// unknown keys). Throws kdswap::Error naming the file and the field.
void applyVolumeParametersJson(const Json& volume, const std::string& what,
                               const std::string& folder, const std::vector<std::string>& others,
                               VolumeOptions& v);
// The table's fields of `v`, as the scene writes them (the inverse of the reader).
Json volumeParametersJson(const VolumeOptions& v);
// The viewer's style state of `v`: the rows it shows, by their viewer keys.
Json viewerStyleState(const VolumeOptions& v);

// A colour r,g,b in [0, 1] from a flag's text or the scene's JSON. Throws kdswap::Error naming
// the flag or field.
glm::vec3 colourOfText(const std::string& text, const std::string& what);
glm::vec3 colourOfJson(const Json& j, const std::string& what);

// A path given in a scene file, relative to the scene's folder; generator specs, absolute paths
// and an HDF5 name's dataset part stay as they are.
std::string sceneRelative(const std::string& sceneFolder, const std::string& path);
// A path as the scene writer writes it: absolute, so that the scene loads from any folder;
// generator specs as they are.
std::string absolutePath(const std::string& path);

}  // namespace kdswap
