// The brick renderer: the brick as a GL_R32F 3D texture, every volume's textures and tables
// (node/layer_textures.h: the first volume's is this one; a gradient as a GL_RGBA16F texture,
// node/gradient_texture.h, built on the first frame whose style needs it), the macro cells
// (value ranges, and per frame their occupancy) as two small 3D textures, one volume's
// pre-integration table as a 256² RGBA32F 2D texture (rebuilt only when the table or the step
// changes). A frame
// draws either one quad over the brick's rectangle with the ray-casting program, or the slice
// triangles back to front with the slicing program (then the caps), into a float framebuffer
// object the size of the rectangle, and reads it back into the compositor's frame in place.
#include "node/volume_renderer.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "src/log.h"

namespace kdswap::node {

void setRenderThreads(int threads) {
    if (threads < 1 || std::getenv("LP_NUM_THREADS")) return;
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);
}

VolumeRenderer::VolumeRenderer() : impl_(std::make_unique<Impl>()) {}
VolumeRenderer::~VolumeRenderer() = default;

std::vector<glm::vec4> VolumeRenderer::gradientTexels() {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    r.context.makeCurrent();
    std::vector<glm::vec4> texels = r.layers.gradient(0).read();
    checkGl("gradient read-back");
    return texels;
}

std::string VolumeRenderer::glDescription() const { return impl_->context.description(); }

void VolumeRenderer::addLayer(const ResampledBrick& brick, bool label) {
    impl_->context.makeCurrent();
    impl_->layers.add(brick, label);
}

void VolumeRenderer::setBrick(const ResampledBrick& brick, const VolumeInfo& volume, bool label) {
    Impl& r = *impl_;
    r.context.makeCurrent();
    const glm::ivec3 d = brick.dims;
    if (d.x > r.max3dTexture || d.y > r.max3dTexture || d.z > r.max3dTexture)
        throw Error(fmt("brick texture ", d.x, "x", d.y, "x", d.z,
                        ": exceeds GL_MAX_3D_TEXTURE_SIZE ", r.max3dTexture,
                        "; use a smaller --brick-res or more ranks"));
    r.index.origin = volume.origin;
    r.index.spacing = volume.spacing;
    r.volumeDims = volume.dims;
    r.ownedIndex = brick.ownedIndexRegion;
    // A sample exactly on the volume's upper face belongs to the brick at that face; every
    // other face is half-open, so a sample on a face shared by two bricks is drawn once.
    for (int a = 0; a < 3; ++a) r.closedHi[a] = brick.ownedIndexRegion.hi[a] >= volume.dims[a] - 1;
    // tex = ((q − lo)/(hi − lo)·(dims − 1) + ½)/dims, the texel centres spanning the domain.
    for (int a = 0; a < 3; ++a) {
        const double lo = brick.indexDomain.lo[a], hi = brick.indexDomain.hi[a];
        if (hi > lo) {
            r.texScale[a] = (d[a] - 1) / ((hi - lo) * d[a]);
            r.texOffset[a] = 0.5 / d[a] - lo * r.texScale[a];
        } else {
            r.texScale[a] = 0.0;
            r.texOffset[a] = 0.5;
        }
    }
    r.brickDims = brick.dims;
    r.hasBrick = true;
    r.layers.setFirst(r.volumeTexture, brick, volume.spacing, label);
    uploadFirst(brick);
}

void VolumeRenderer::updateBrick(int volume, const ResampledBrick& brick) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(brick.dims == r.brickDims);
    r.context.makeCurrent();
    r.layers.replace(volume, brick);
    if (volume == 0) uploadFirst(brick);
}

void VolumeRenderer::setRate(int volume, const ResampledBrick& rate) {
    impl_->context.makeCurrent();
    impl_->layers.setRate(volume, rate);
}

void VolumeRenderer::setStrokes(int volume, const std::vector<Stroke>& strokes) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(volume >= 0 && volume < kMaxVolumes);
    // Whole (each brick keeps the fragments it owns: node/shaders/stroke.frag), in segments of
    // two cells at least.
    const glm::dvec3 s = glm::abs(r.index.spacing);
    r.strokePieces[volume] = strokePieces(strokes, 2.0 * std::min({s.x, s.y, s.z}));
    float top = 0.0f;
    for (const Stroke& stroke : strokes)
        for (float v : stroke.speeds) top = std::max(top, v);
    r.strokeSpeedMax[volume] = top;
}

bool VolumeRenderer::Impl::drawsStrokes(const RenderParams& params) const {
    if (params.method != RenderMethod::Raycast) return false;
    for (int i = 0; i < params.volumeCount; ++i) {
        const VolumeLayer& l = params.layers[i];
        if (l.visible && l.style.strokes.count > 0 && !strokePieces[i].empty()) return true;
    }
    return false;
}

std::vector<StrokeVertex> VolumeRenderer::Impl::strokeTriangles(const RenderParams& params,
                                                                const CameraFrame& camera,
                                                                const Rect& rect) const {
    std::vector<StrokeVertex> all;
    const Box3d region = worldFromIndex(index, ownedIndex);
    for (int i = 0; i < params.volumeCount; ++i) {
        const VolumeLayer& l = params.layers[i];
        if (!l.visible || l.style.strokes.count <= 0) continue;
        const std::vector<StrokeVertex> v =
            strokeRibbons(strokePieces[i], camera, params.width, params.height, rect, region,
                          l.style.strokes, strokeSpeedMax[i]);
        all.insert(all.end(), v.begin(), v.end());
    }
    return all;
}

void VolumeRenderer::uploadFirst(const ResampledBrick& brick) {
    Impl& r = *impl_;
    const glm::ivec3 d = brick.dims;
    KDSWAP_CHECK_EQ(static_cast<long long>(brick.values.size()),
                    static_cast<long long>(d.x) * d.y * d.z);
    glActiveTexture(GL_TEXTURE0 + kScratchUnit);
    glBindTexture(GL_TEXTURE_3D, r.volumeTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_R32F, d.x, d.y, d.z, 0, GL_RED, GL_FLOAT,
                 brick.values.data());
    checkGl("brick upload");
    // The cells' value ranges, for one volume's projections' leaps: the first layer's grid,
    // built from these texels already (LayerTextures::uploadValues).
    const EmptySpaceGrid& cells = r.layers.cells();
    const glm::ivec3 c = cells.cells();
    glBindTexture(GL_TEXTURE_3D, r.cellRangeTexture);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_RG32F, c.x, c.y, c.z, 0, GL_RG, GL_FLOAT,
                 cells.ranges().data());
    glActiveTexture(GL_TEXTURE0);
    checkGl("cell ranges");
}

}  // namespace kdswap::node
