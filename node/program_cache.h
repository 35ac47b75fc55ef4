// GL programs of the brick renderer, compiled on first use and kept, keyed by their variant:
// one source per method (node/shaders/raycast.frag, slice.frag, over common.glsl and
// fusion.glsl), for one volume and several alike, with the variant's features as #defines, so
// each program carries only the code its frame needs.
// Node-internal: GL types stay in node/.
#pragma once

#include <GL/gl.h>

#include <map>
#include <string>
#include <unordered_map>

#include "src/render_style.h"

namespace kdswap::node {

struct ShaderVariant {
    RenderMethod method = RenderMethod::Raycast;
    bool capPass = false;    // slicing: the caps, drawn after the slices
    bool proxyPass = false;  // ray casting: the occupied blocks' faces (ray start and end)
    bool proxy = false;      // ray casting: rays start and end where the proxy pass says
    bool orthographic = false;
    bool preintegrated = false;
    Projection projection = Projection::Composite;
    int clipPlanes = 0;
    bool clipBox = false;
    bool capping = false;
    bool withDepth = false;
    bool leap = true;
    bool countSamples = false;
    bool front = false;       // rays stop at the opacity the bricks in front leave
    bool strokes = false;     // rays blend in the stroke pass's fragments (node/stroke_layer.h)
    bool strokePass = false;  // the stroke pass itself: ribbons into the fragment lists
    int volumes = 1;          // the frame's volumes (node/layer_textures.h)
    bool fused = false;       // RenderParams::fused: a projection writes every volume's value
    int fusionMode = 0;       // Fusion, as int
    int layerFeatures[4] = {0, 0, 0, 0};  // per volume: LayerTextures::features

    // The #define lines, also the cache key.
    std::string defines() const;
};

// A linked program and its uniform locations (looked up once each).
class Program {
  public:
    Program() = default;
    explicit Program(GLuint id) : id_(id) {}
    GLuint id() const { return id_; }
    GLint location(const char* name);

  private:
    GLuint id_ = 0;
    std::unordered_map<std::string, GLint> locations_;
};

// Compiles and links a compute program from `source` (after "#version 450 core"). Throws
// kdswap::Error with the compiler's log, naming `what`, when that fails.
GLuint linkComputeProgram(const char* source, const std::string& what);

class ProgramCache {
  public:
    ProgramCache() = default;
    ~ProgramCache();
    ProgramCache(const ProgramCache&) = delete;
    ProgramCache& operator=(const ProgramCache&) = delete;

    // The program of `variant`, compiled and linked on first use. Throws kdswap::Error with
    // the compiler's log when that fails.
    Program& get(const ShaderVariant& variant);
    std::size_t size() const { return programs_.size(); }

  private:
    std::map<std::string, Program> programs_;
};

}  // namespace kdswap::node
