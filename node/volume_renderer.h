// Renders one brick through OSMesa, by ray casting in the fragment shader or by 3D-texture
// slicing (RenderParams::method), straight into the compositor's rgba32f frame. Every GL/OSMesa
// type stays inside node/.
//
// Both methods take the same global samples, view depths t_k = k·Δs with k integer, the same on
// every rank: the shaders recompute each sample point from the pixel with the same float
// arithmetic on every rank and keep it only when it lies in the brick's owned region
// (half-open, closed at the volume's upper faces), so every sample of the whole volume is drawn
// by exactly one brick and images are seamless at any rank count. The per-sample model —
// classification, styles, isosurfaces, clipping — is docs/styles.md, the same as the CPU
// reference (src/reference_render.h).
//
// Empty space costs nothing: a brick whose value range the classification maps to zero opacity
// does no GL work; the rectangle drawn covers only the occupied macro cells
// (node/empty_space.h); rays leap over empty cells and stop at the early-termination opacity.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <vector>

#include "compositor/frame.h"
#include "node/layer_tables.h"
#include "src/flow/stroke_geometry.h"
#include "src/frame_message.h"
#include "src/gradient_opacity.h"
#include "src/render_params.h"
#include "src/resample.h"
#include "src/transfer_function.h"
#include "src/volume.h"

namespace kdswap::node {

// Sets LP_NUM_THREADS to `threads` unless the user has set it. Call before the first context.
void setRenderThreads(int threads);

// What one render did, for benchmarks.
struct RenderCounters {
    bool empty = false;     // nothing drawn (empty brick or off screen)
    long long pixels = 0;   // fragments of the rectangle (ray casting) or all slices
    long long samples = 0;  // volume texture samples (only when counting is asked)
};

class VolumeRenderer {
  public:
    // Creates the OSMesa context (GL 4.5 compatibility). Throws kdswap::Error if it cannot.
    VolumeRenderer();
    ~VolumeRenderer();
    VolumeRenderer(const VolumeRenderer&) = delete;
    VolumeRenderer& operator=(const VolumeRenderer&) = delete;

    // Uploads the brick's samples as a 3D texture and builds its macro cells. `volume` gives
    // the world transform (origin, spacing) and the global dims: the scene grid's
    // (src/scene_grid.h). `label`: the brick is a label map's (drawn fused).
    void setBrick(const ResampledBrick& brick, const VolumeInfo& volume, bool label = false);
    // A further volume of a fused scene, resampled onto the same texels (node/layer_textures.h).
    void addLayer(const ResampledBrick& brick, bool label);
    // New texels for volume `volume` (0: setBrick's; the same layout): a time step.
    void updateBrick(int volume, const ResampledBrick& brick);
    // Temporal enhancement: |∂f/∂t| at volume `volume`'s texels (data units per step).
    void setRate(int volume, const ResampledBrick& rate);
    // The strokes of volume `volume` (every stroke of the scene: session/stroke_lines.h), kept
    // cut to this brick and drawn while the volume's style has strokes (ray casting only).
    void setStrokes(int volume, const std::vector<Stroke>& strokes);

    // Renders the brick for `params`, every volume classified by its tables in `tables` (one
    // a volume: layerTablesOf a frame message), into `frame` (rgba32f, params.width ×
    // params.height, with depth when params.withDepth): its pixels inside the brick's screen
    // rectangle, and frame.active = that rectangle (empty when the brick draws nothing); the
    // rest of the frame is left as it was. Composite pixels are premultiplied RGBA; one
    // volume's projections write (value, count, 0, coverage) for the compositor's
    // max/min/sum, a fused frame's every volume's value (src/projection.h). `countSamples`
    // (slow) counts the volume samples into `counters`. Throws kdswap::Error on a GL error or
    // an image larger than GL allows.
    // `frontTransmittance` (optional, ray casting): per tileSize² pixel tile, ⌈W/tileSize⌉ ×
    // ⌈H/tileSize⌉ row by row, the transmittance the bricks in front leave (node/occlusion.h);
    // rays stop once it times their own is down to 1 − earlyTermination.
    void render(const RenderParams& params, const std::vector<LayerTables>& tables,
                comp::Frame& frame, RenderCounters* counters = nullptr, bool countSamples = false,
                const std::vector<float>* frontTransmittance = nullptr, int tileSize = 0);
    // One volume: its transfer function and, when its style uses it, its gradient-opacity
    // table (params.layers[0] takes their ranges).
    void render(const RenderParams& params, const TransferFunction& tf,
                const GradientOpacity* gradientOpacity, comp::Frame& frame,
                RenderCounters* counters = nullptr, bool countSamples = false,
                const std::vector<float>* frontTransmittance = nullptr, int tileSize = 0);

    // The occlusion pass: the opacity this brick gives the rays through the corners of the
    // tileSize² pixel tiles — corner (i, j) is frame pixel (tileSize·i, tileSize·j),
    // (⌈W/tileSize⌉ + 1) × (⌈H/tileSize⌉ + 1) values row by row, 0 where the brick draws
    // nothing. One ray a tile, by ray casting whatever the method; composite projection only.
    std::vector<float> cornerOpacity(const RenderParams& params,
                                     const std::vector<LayerTables>& tables, int tileSize);
    std::vector<float> cornerOpacity(const RenderParams& params, const TransferFunction& tf,
                                     const GradientOpacity* gradientOpacity, int tileSize);

    // The brick's gradient texture (node/gradient_texture.h), built if it is not yet, read back
    // and decoded: (∇f in data units per world unit, w) per texel, x fastest. For tests.
    std::vector<glm::vec4> gradientTexels();

    // "OpenGL 4.5 (Compatibility Profile) Mesa 22.3 ... llvmpipe" for logs.
    std::string glDescription() const;

  private:
    struct Impl;
    struct Plan;
    Plan plan(const RenderParams& params, const std::vector<LayerTables>& tables);
    // The first volume's texture and cell ranges, after the layers hold the same brick as
    // their first.
    void uploadFirst(const ResampledBrick& brick);
    std::unique_ptr<Impl> impl_;
};

}  // namespace kdswap::node
