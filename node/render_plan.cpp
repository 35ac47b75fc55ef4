// The plan of a brick's frame, made before any GL work: whether it draws, the rays' box, the
// pixels they cover and the program variant (see renderer_state.h).
#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "src/log.h"
#include "src/preintegration.h"

namespace kdswap::node {

VolumeRenderer::Plan VolumeRenderer::plan(const RenderParams& params, const TransferFunction& tf,
                                          const GradientOpacity* gradientOpacity) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    KDSWAP_CHECK_EQ(static_cast<int>(tf.table().size()), TransferFunction::kTableSize);
    const int W = params.width, H = params.height;
    r.checkImageSize(W, H);
    Plan plan;
    const VolumeStyle& st = params.layers[0].style;
    const bool composite = st.projection == Projection::Composite;
    const bool pre = composite && params.classification == Classification::Pre;
    const int isoCount = composite ? st.isoCount : 0;
    // Pre-integration looks the table up bilinearly, a bin beyond the segment's values.
    const double widen =
        pre ? (tf.rangeMax() - tf.rangeMin()) / (PreintegrationTable::kSize - 1) : 0.0;
    // A brick the classification cannot make visible does no GL work (projections look at
    // every finite value).
    if (composite && params.emptySpaceSkipping) {
        bool visible = tf.maxOpacity(r.minValue - widen, r.maxValue + widen) > 0.0f;
        for (int i = 0; i < isoCount && !visible; ++i)
            visible = st.iso[i].value >= r.minValue && st.iso[i].value <= r.maxValue;
        if (!visible) return plan;
    }

    r.context.makeCurrent();
    if (st.needsGradient()) r.ensureGradientField();
    r.updateTables(params, tf, gradientOpacity);
    r.updateOccupancy(params, tf, widen);
    Box3d box =
        params.emptySpaceSkipping ? r.cells.occupiedBox(r.occupancy, r.ownedIndex) : r.ownedIndex;
    if (box.hi.x < box.lo.x || box.hi.y < box.lo.y || box.hi.z < box.lo.z) return plan;
    plan.camera = cameraFrame(params.camera, static_cast<double>(W) / H);
    // Segments (pre-integration) and isosurface crossings reach one step beyond a sample:
    // those starting in an empty cell next to an occupied one still count.
    if (pre || isoCount > 0) box = r.grownByAStep(box, plan.camera, params.sampleDistance);
    plan.box = box;
    plan.rect = screenRect(plan.camera, worldFromIndex(r.index, box), W, H);
    if (plan.rect.empty()) return plan;

    ShaderVariant& v = plan.variant;
    v.method = params.method;
    v.orthographic = plan.camera.orthographic;
    v.preintegrated = pre;
    v.projection = st.projection;
    v.shading = composite ? st.shading : Shading::None;
    v.silhouettes = composite && st.silhouettes.enabled;
    v.gradientOpacity = composite && st.gradientOpacity;
    v.depthCue = composite && st.depthCue.enabled;
    v.isoCount = isoCount;
    v.clipPlanes = params.clip.planeCount;
    v.clipBox = params.clip.box;
    v.capping = composite && params.clip.active() && params.clip.capping;
    v.withDepth = params.withDepth;
    // A projection's depth is its first sample over the threshold: no leaps past it.
    v.leap = params.emptySpaceSkipping && (composite || !params.withDepth);
    plan.draws = true;
    return plan;
}

VolumeRenderer::Plan VolumeRenderer::planFused(const FrameMessage& message) {
    Impl& r = *impl_;
    const RenderParams& params = message.params;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    const int W = params.width, H = params.height;
    r.checkImageSize(W, H);
    Plan plan;
    plan.box = r.ownedIndex;
    // Projections look at every finite value: no box but the brick's, no leaps.
    const bool composite = params.layers[0].style.projection == Projection::Composite;
    // The cells some volume can show, before any GL work: the rays' box (none: the brick draws
    // nothing), and the cells the rays leap over.
    std::vector<std::uint8_t> occupancy;
    if (params.emptySpaceSkipping && composite) {
        occupancy = r.fused.occupancy(message);
        plan.box = r.fused.cells().occupiedBox(occupancy, r.ownedIndex);
        if (plan.box.hi.x < plan.box.lo.x || plan.box.hi.y < plan.box.lo.y ||
            plan.box.hi.z < plan.box.lo.z)
            return plan;
    }
    r.context.makeCurrent();
    r.fused.update(message);
    plan.camera = cameraFrame(params.camera, static_cast<double>(W) / H);
    // Isosurface crossings reach one step beyond a sample, as in plan().
    bool isos = false;
    for (int i = 0; i < params.volumeCount; ++i)
        isos =
            isos || (composite && params.layers[i].visible && params.layers[i].style.isoCount > 0);
    if (isos && params.emptySpaceSkipping)
        plan.box = r.grownByAStep(plan.box, plan.camera, params.sampleDistance);
    const std::uint64_t key = hashBytes(occupancy.data(), occupancy.size());
    if (params.emptySpaceSkipping && composite && key != r.fusedOccupancyKey) {
        // The occupancy texture is shared with the single-volume path, which then rebuilds it.
        const glm::ivec3 c = r.fused.cells().cells();
        glActiveTexture(GL_TEXTURE0 + kOccupancyUnit);
        glBindTexture(GL_TEXTURE_3D, r.occupancyTexture);
        glTexImage3D(GL_TEXTURE_3D, 0, GL_R8, c.x, c.y, c.z, 0, GL_RED, GL_UNSIGNED_BYTE,
                     occupancy.data());
        glActiveTexture(GL_TEXTURE0);
        checkGl("fused occupancy");
        r.occupancyKey = 0;
        r.fusedOccupancyKey = key;
    }
    plan.rect = screenRect(plan.camera, worldFromIndex(r.index, plan.box), W, H);
    if (plan.rect.empty()) return plan;
    ShaderVariant& v = plan.variant;
    v.method = params.method;
    v.orthographic = plan.camera.orthographic;
    v.fusedVolumes = params.volumeCount;
    v.fusionMode = static_cast<int>(params.fusion);
    v.projection = params.layers[0].style.projection;
    for (int i = 0; i < params.volumeCount; ++i)
        v.layerFeatures[i] = r.fused.features(i, params.layers[i]);
    v.clipPlanes = params.clip.planeCount;
    v.clipBox = params.clip.box;
    v.withDepth = params.withDepth;
    v.leap = params.emptySpaceSkipping && composite;
    plan.draws = true;
    return plan;
}

}  // namespace kdswap::node
