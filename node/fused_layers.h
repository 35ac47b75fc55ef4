// The GL side of fused volumes (RenderParams::fused): each volume's brick texture on the
// shared texels (the first is the renderer's own volume texture), its table (a scalar volume's
// transfer function, a label map's entry per label), its weight table and, when its style
// shades, its gradient texture (a label map's of its labelled region, label ≠ 0, so that
// region boundaries shade and labels are never blended); and the uniforms of
// node/shaders/fusion.glsl. Node-internal: GL types stay in node/.
#pragma once

#include <GL/gl.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "node/empty_space.h"
#include "node/gradient_texture.h"
#include "node/program_cache.h"
#include "src/frame_message.h"
#include "src/resample.h"

namespace kdswap::node {

class FusedLayers {
  public:
    FusedLayers() = default;
    ~FusedLayers();
    FusedLayers(const FusedLayers&) = delete;
    FusedLayers& operator=(const FusedLayers&) = delete;

    // Layer 0 is the renderer's volume texture holding `brick`; later layers upload theirs.
    // `spacing`: the scene grid's. Needs the context current.
    void setFirst(GLuint volumeTexture, const ResampledBrick& brick, glm::dvec3 spacing,
                  bool label);
    void add(const ResampledBrick& brick, bool label);
    // New texels for layer i (a time step; layer 0's texture is the renderer's, uploaded by it).
    void replace(int i, const ResampledBrick& brick);
    // Temporal enhancement: the rate |∂f/∂t| at layer i's texels.
    void setRate(int i, const ResampledBrick& rate);
    int count() const { return static_cast<int>(layers_.size()); }
    // The macro cells some visible volume can show this frame: the union of each volume's
    // occupancy (a weight, gradient opacity, depth cueing and temporal enhancement only scale
    // opacity down, so each volume's transfer function or label table bounds it). The cells'
    // geometry is cells()'s, the same for every volume (they share the texels).
    std::vector<std::uint8_t> occupancy(const FrameMessage& message) const;
    const EmptySpaceGrid& cells() const { return layers_[0].cells; }
    // Uploads the frame's tables where they changed and builds the gradients its styles need.
    void update(const FrameMessage& message);
    // Binds every layer's textures from texture unit `firstUnit` on (kUnitsPerLayer a layer).
    static constexpr int kUnitsPerLayer = 5;
    void bind(int firstUnit) const;
    // What layer i's sample does this frame, as the program's LAYER_FEATURES_i (fusion.glsl).
    int features(int i, const VolumeLayer& layer) const;
    // The uniforms of fusion.glsl for `message`'s layers.
    void setUniforms(Program& program, const FrameMessage& message, int firstUnit) const;

  private:
    struct Layer {
        GLuint volume = 0;  // layer 0: the renderer's (not owned)
        bool ownsVolume = false;
        GLuint mask = 0;  // label maps: the labelled region, for the gradient
        GLuint table = 0;
        GLuint aux = 0;  // per rate or weighting value: (weight, temporal colour, temporal opacity)
        GLuint rate = 0;  // temporal enhancement: |∂f/∂t| per texel
        bool hasRate = false;
        bool label = false;
        ResampledBrick layout;  // dims, domain and value range (no values)
        EmptySpaceGrid cells;   // of the volume's texels (a label map's: of its label values)
        std::unique_ptr<GradientTexture> gradient;
        std::uint64_t tableHash = 0, auxHash = 0;
    };
    void upload(Layer& layer, const ResampledBrick& brick, bool label);
    void uploadValues(Layer& layer, const ResampledBrick& brick);
    std::vector<Layer> layers_;
    glm::dvec3 spacing_{1.0};
};

// Whether volume i's style needs its gradient texture.
bool layerNeedsGradient(const VolumeLayer& layer);

}  // namespace kdswap::node
