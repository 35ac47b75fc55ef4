// The brick renderer's state (VolumeRenderer::Impl, node/volume_renderer.h), shared by the
// files that make a frame: its GL objects and the brick they hold (renderer_state.cpp), the
// per-frame tables and uniforms (renderer_uniforms.cpp), the plan of a frame
// (render_plan.cpp) and the frame itself (render_frame.cpp). Node-internal.
#pragma once

#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "compositor/frame.h"
#include "node/empty_space.h"
#include "node/layer_textures.h"
#include "node/osmesa_context.h"
#include "node/program_cache.h"
#include "node/slicing.h"
#include "node/stroke_layer.h"
#include "node/volume_renderer.h"
#include "src/projection.h"

namespace kdswap::node {

inline glm::vec3 v3(const glm::dvec3& v) { return glm::vec3(v); }

// Texture units. Uploads bind on unit 0, which no program samples.
enum Unit : int {
    kScratchUnit = 0,
    kPreintUnit,
    kPreintHalfUnit,
    kOccupancyUnit,
    kCellRangeUnit,
    kEnterUnit,
    kLeaveUnit,
    kFrontUnit,
    kLayerUnit  // the volumes': LayerTextures::kUnitsPerLayer units each
};

// Pre-integration: a second difference along the ray above this many table bins may hide a
// segment whose midpoint is a bin off its chord (a quadratic's midpoint is off by d2/8).
constexpr double kCurveBins = 4.0;

// Proxy blocks are this many macro cells a side (32 texels).
constexpr int kProxyCells = 4;

// One vertex of the proxy geometry: clip position (w = view depth in perspective) and the
// view depth itself.
struct ProxyVertex {
    float position[4];
    float depth;
};

struct VolumeRenderer::Impl {
    OsmesaContext context;
    ProgramCache programs;
    GLuint sliceVao = 0, sliceVbo = 0, quadVao = 0, quadVbo = 0;
    GLuint volumeTexture = 0, preintTexture = 0, preintHalfTexture = 0;
    GLuint occupancyTexture = 0, cellRangeTexture = 0, counterBuffer = 0;
    GLuint fbo = 0, colorBuffer = 0, depthBuffer = 0;
    GLuint proxyFbo = 0, enterTexture = 0, leaveTexture = 0, proxyVao = 0, proxyVbo = 0;
    GLuint frontTexture = 0;
    int fboWidth = 0, fboHeight = 0;  // renderbuffer capacity (grows, never shrinks)
    bool fboHasDepth = false;
    GLint maxRenderbuffer = 0, max3dTexture = 0, maxViewport[2] = {0, 0};

    // The brick.
    bool hasBrick = false;
    IndexFrame index;
    glm::ivec3 volumeDims{0};
    Box3d ownedIndex;
    glm::bvec3 closedHi{false};
    glm::dvec3 texScale{0.0}, texOffset{0.0};
    glm::ivec3 brickDims{0};
    LayerTextures layers;  // every volume's textures, the first the brick's own
    // Each volume's strokes cut to the brick, and the largest speed over all its strokes (the
    // top of the speed ramp, the same on every rank); the stroke pass, made on first use.
    std::vector<StrokePiece> strokePieces[kMaxVolumes];
    float strokeSpeedMax[kMaxVolumes] = {0.0f, 0.0f, 0.0f, 0.0f};
    std::unique_ptr<StrokeLayer> strokeLayer;
    bool checkedStrokes = false;
    // Whether the frame draws strokes in this brick: a visible volume with strokes and pieces.
    bool drawsStrokes(const RenderParams& params) const;
    // The frame's stroke triangles in the viewport of `rect`.
    std::vector<StrokeVertex> strokeTriangles(const RenderParams& params, const CameraFrame& camera,
                                              const Rect& rect) const;

    // What the textures hold now, so unchanged tables are not uploaded or rebuilt again.
    std::uint64_t preintKey = 0;

    Impl();
    ~Impl();

    // `box` (index space) grown by one ray step each way, within the owned region: segments and
    // isosurface crossings reach a step beyond their sample.
    Box3d grownByAStep(const Box3d& box, const CameraFrame& camera, double sampleDistance) const;

    // An image of W×H pixels must fit the renderbuffer and the viewport.
    void checkImageSize(int W, int H) const;

    // Grows the renderbuffers to hold w×h (they are reused across frames).
    void ensureFramebuffer(int w, int h, bool withDepth);

    // The pre-integration tables of `tf` for the frame's step, rebuilt only when they changed.
    void updatePreintegration(const RenderParams& params, const TransferFunction& tf);

    // The occupancy texture, uploaded when the frame's occupancy changed.
    void updateOccupancy(const RenderParams& params, const std::vector<LayerTables>& tables,
                         double widen);

    void bindTextures();

    // The scene's uniforms (the rays, the brick, the clipping, the step) and every volume's.
    void setUniforms(Program& prog, const RenderParams& params,
                     const std::vector<LayerTables>& tables, const CameraFrame& frame,
                     const Rect& rect, const Box3d& rayBox);

    // The clip planes and box in the brick's index space.
    void setClipUniforms(Program& prog, const Clipping& c);

    // The proxy pass into the enter and leave textures (rays start and stop where the occupied
    // blocks do), false where it cannot be drawn (a block behind a perspective eye: the rays
    // march the whole box); it leaves the frame's framebuffer bound.
    bool proxyPass(const CameraFrame& camera, const Box3d& box, int W, int H, const Rect& rect,
                   bool withDepth);
    // The rectangle's pixels (and depth) from the framebuffer straight into `frame`.
    void readBack(comp::Frame& frame, const Rect& rect, int W, bool withDepth);
};

// What a frame of this brick draws, decided before any GL work.
struct VolumeRenderer::Plan {
    bool draws = false;
    CameraFrame camera;
    Box3d box;  // index space: where samples worth taking lie
    Rect rect;  // the pixels whose rays can meet it
    ShaderVariant variant;
};

}  // namespace kdswap::node
