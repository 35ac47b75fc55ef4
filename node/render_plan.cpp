// The plan of a brick's frame, one for one volume and for several, made before any GL work:
// whether it draws, the rays' box, the pixels they cover and the program variant (see
// renderer_state.h).
#include <algorithm>
#include <cmath>

#include "node/gl_helpers.h"
#include "node/renderer_state.h"
#include "src/log.h"
#include "src/preintegration.h"

namespace kdswap::node {

VolumeRenderer::Plan VolumeRenderer::plan(const RenderParams& params,
                                          const std::vector<LayerTables>& tables) {
    Impl& r = *impl_;
    KDSWAP_CHECK(r.hasBrick);
    KDSWAP_CHECK(params.sampleDistance > 0.0);
    KDSWAP_CHECK(params.opacityUnitDistance > 0.0);
    KDSWAP_CHECK_EQ(params.volumeCount, r.layers.count());
    KDSWAP_CHECK_EQ(static_cast<int>(tables.size()), params.volumeCount);
    const int W = params.width, H = params.height;
    r.checkImageSize(W, H);
    Plan plan;
    // Every volume has the first one's projection: fused volumes are projected together.
    const bool composite = params.layers[0].style.projection == Projection::Composite;
    // Pre-integration is of one scalar volume (several are fused with post-classification).
    const bool pre = composite && params.classification == Classification::Pre && !params.fused;
    // Pre-integration looks the table up bilinearly, a bin beyond the segment's values.
    const VolumeLayer& first = params.layers[0];
    const double widen =
        pre ? (first.tfRangeMax - first.tfRangeMin) / (PreintegrationTable::kSize - 1) : 0.0;
    // A brick no volume can make visible does no GL work; strokes are drawn anyway.
    const bool strokes = r.drawsStrokes(params);
    if (params.emptySpaceSkipping && !strokes && !r.layers.anyVisible(params, tables, widen))
        return plan;

    r.context.makeCurrent();
    r.layers.update(params, tables);
    if (pre)
        r.updatePreintegration(
            params, TransferFunction(first.tfRangeMin, first.tfRangeMax, *tables[0].table));
    r.updateOccupancy(params, tables, widen);
    Box3d box = params.emptySpaceSkipping
                    ? r.layers.cells().occupiedBox(r.layers.occupancy(), r.ownedIndex)
                    : r.ownedIndex;
    // Strokes may lie anywhere in the owned region: the rays cover it all (they leap the empty
    // cells).
    if (strokes) box = r.ownedIndex;
    if (box.hi.x < box.lo.x || box.hi.y < box.lo.y || box.hi.z < box.lo.z) return plan;
    plan.camera = cameraFrame(params.camera, static_cast<double>(W) / H);
    ShaderVariant& v = plan.variant;
    bool isos = false;
    for (int i = 0; i < params.volumeCount; ++i) {
        v.layerFeatures[i] = r.layers.features(i, params.layers[i]);
        isos = isos || layerIsoCount(v.layerFeatures[i]) > 0;
    }
    // Segments (pre-integration) and isosurface crossings reach one step beyond a sample:
    // those starting in an empty cell next to an occupied one still count.
    if ((pre || isos) && params.emptySpaceSkipping)
        box = r.grownByAStep(box, plan.camera, params.sampleDistance);
    plan.box = box;
    plan.rect = screenRect(plan.camera, worldFromIndex(r.index, box), W, H);
    if (strokes) {
        // A ribbon reaches half its width past the region's outline.
        float widest = 0.0f;
        for (int i = 0; i < params.volumeCount; ++i)
            widest = std::max(widest, params.layers[i].style.strokes.width);
        const int grow = static_cast<int>(std::ceil(widest)) + 1;
        plan.rect =
            Rect{plan.rect.x0 - grow, plan.rect.y0 - grow, plan.rect.x1 + grow, plan.rect.y1 + grow}
                .intersect(Rect{0, 0, W, H});
    }
    if (plan.rect.empty()) return plan;

    v.method = params.method;
    v.orthographic = plan.camera.orthographic;
    v.preintegrated = pre;
    v.projection = params.layers[0].style.projection;
    v.volumes = params.volumeCount;
    v.fused = params.fused;
    v.fusionMode = static_cast<int>(params.fusion);
    v.clipPlanes = params.clip.planeCount;
    v.clipBox = params.clip.box;
    v.capping = composite && !params.fused && params.clip.active() && params.clip.capping;
    v.withDepth = params.withDepth;
    v.strokes = strokes;
    // A projection's depth is its first sample over the threshold: no leaps past it; fused
    // projections leap nowhere (the cells' ranges are the first volume's).
    v.leap = params.emptySpaceSkipping && (composite || (!params.withDepth && !params.fused));
    plan.draws = true;
    return plan;
}

}  // namespace kdswap::node
