// The GL side of a frame's volumes, one of them or several (RenderParams::layers): each
// volume's brick texture on the shared texels (the first is the renderer's own volume
// texture), its table (a scalar volume's transfer function, a label map's entry per label),
// its aux table (weight, temporal colour, temporal opacity, gradient opacity) and, when its
// style needs one, its gradient texture (a label map's of its labelled region, label ≠ 0, so
// that region boundaries shade and labels are never blended); the macro cells some volume can
// show; and the per-volume uniforms of node/shaders/common.glsl. Node-internal: GL types stay
// in node/.
#pragma once

#include <GL/gl.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "node/empty_space.h"
#include "node/gradient_texture.h"
#include "node/layer_tables.h"
#include "node/program_cache.h"
#include "src/frame_message.h"
#include "src/resample.h"

namespace kdswap::node {

class LayerTextures {
  public:
    LayerTextures() = default;
    ~LayerTextures();
    LayerTextures(const LayerTextures&) = delete;
    LayerTextures& operator=(const LayerTextures&) = delete;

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
    const EmptySpaceGrid& cells() const { return layers_[0].cells; }

    // Whether some visible volume can show anything in the brick, from the value ranges alone
    // (no GL work): its table has opacity over [min − widen, max + widen] (a label map's: at
    // a label in its range), or the range holds one of its isovalues; projections look at
    // every finite value.
    bool anyVisible(const RenderParams& params, const std::vector<LayerTables>& tables,
                    double widen) const;
    // The macro cells some visible volume can show this frame: the union of each volume's
    // occupancy (a weight, gradient opacity, depth cueing and temporal enhancement only scale
    // opacity down, so each volume's table bounds it; pre-integration widens a scalar table's
    // reach by `widen`); for projections, the cells with a finite texel. Recomputed only when
    // what it depends on changed; true when it did.
    bool updateOccupancy(const RenderParams& params, const std::vector<LayerTables>& tables,
                         double widen);
    const std::vector<std::uint8_t>& occupancy() const { return occupancy_; }

    // Uploads the frame's tables where they changed and builds the gradients its styles need.
    void update(const RenderParams& params, const std::vector<LayerTables>& tables);
    // Binds every layer's textures from texture unit `firstUnit` on (kUnitsPerLayer a layer).
    static constexpr int kUnitsPerLayer = 5;
    void bind(int firstUnit) const;
    // What layer i's sample does this frame, as the program's LAYER_FEATURES_i (common.glsl).
    int features(int i, const VolumeLayer& layer) const;
    // The per-volume uniforms of common.glsl for the frame's layers.
    void setUniforms(Program& program, const RenderParams& params,
                     const std::vector<LayerTables>& tables, int firstUnit) const;
    // Layer i's gradient texture, built if it is not yet (a scalar layer's).
    GradientTexture& gradient(int i);

  private:
    struct Layer {
        GLuint volume = 0;  // layer 0: the renderer's (not owned)
        bool ownsVolume = false;
        GLuint mask = 0;  // label maps: the labelled region, for the gradient
        GLuint table = 0;
        GLuint aux = 0;  // per value: (weight, temporal colour, temporal opacity, gradient opacity)
        GLuint rate = 0;  // temporal enhancement: |∂f/∂t| per texel
        bool hasRate = false;
        bool label = false;
        ResampledBrick layout;  // dims, domain and value range (no values; a label map's 0–1)
        float minValue = 0.0f, maxValue = 0.0f;  // of the texels
        EmptySpaceGrid cells;  // of the volume's texels (a label map's: of its label values)
        std::unique_ptr<GradientTexture> gradient;
        std::uint64_t tableHash = 0, auxHash = 0;
    };
    void upload(Layer& layer, const ResampledBrick& brick, bool label);
    void uploadValues(Layer& layer, const ResampledBrick& brick);
    void buildGradient(Layer& layer);
    std::vector<Layer> layers_;
    glm::dvec3 spacing_{1.0};
    std::vector<std::uint8_t> occupancy_;
    std::uint64_t occupancyKey_ = 0;
    std::uint64_t generation_ = 0;  // counts texel uploads: new texels, new occupancy
};

// What a volume's sample does, fixed per program (LayerTextures::features, the shaders'
// LAYER_FEATURES_i): bits 1 visible, 2 label map, 4 weighted, 8 gradient, 16 temporal, 32
// silhouettes, 64 depth cue, shading in bits 7–8 (0 none, 1 Phong, 2 Gooch), 512 gradient
// opacity, the number of isosurfaces in bits 10–12.
inline int layerIsoCount(int features) { return (features >> 10) & 7; }

// Whether volume i's style needs its gradient texture.
bool layerNeedsGradient(const VolumeLayer& layer);

}  // namespace kdswap::node
