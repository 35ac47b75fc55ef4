// The scene the frames are made of, and each frame's parameters (see scene.h).
#include "host/scene.h"

#include <algorithm>
#include <cmath>

#include "src/log.h"

namespace kdswap::host {
namespace {

double smallestSpacing(const VolumeInfo& v) {
    const glm::dvec3 s = glm::abs(v.spacing);
    return std::min({s.x, s.y, s.z});
}

// A volume's gradient-opacity table: a preset (scaled with the transfer function's range per
// smallest voxel spacing), a file, or inline points.
GradientOpacity resolveGradientOpacity(const VolumeOptions& o, const TransferFunction& tf,
                                       const VolumeInfo& grid) {
    const double scale = 0.1 * (tf.rangeMax() - tf.rangeMin()) / smallestSpacing(grid);
    if (!o.gradientOpacityJson.empty()) {
        const auto points = parseOpacityPoints(o.gradientOpacityJson, o.gradientOpacityWhat);
        validateGradientPoints(points, o.gradientOpacityWhat);
        return makeGradientOpacity(points);
    }
    return readGradientOpacity(o.gradientOpacity, scale, o.gradientOpacityWhat);
}

// The grey ramp over the data when no transfer function was given.
void defaultTransferFunction(HostVolume& v, const VolumeData& data) {
    if (v.tfGiven) return;
    double lo = data.min, hi = data.max;
    if (!(lo < hi)) hi = lo + 1.0;
    v.tfSpec.name = "grey ramp";
    v.tfSpec.colors = {{lo, glm::dvec3(0.0)}, {hi, glm::dvec3(1.0)}};
}

LayerScene resolveLayer(HostState& host, int i, const std::vector<VolumeData>& data) {
    HostVolume& hv = host.volumes[static_cast<std::size_t>(i)];
    const VolumeOptions& vo = host.options.volumes[i];
    const VolumeData& d = data[static_cast<std::size_t>(i)];
    LayerScene layer;
    defaultTransferFunction(hv, d);
    layer.tf = TransferFunction(hv.tfSpec);
    if (vo.label) {
        int size = static_cast<int>(std::max(d.max, 0.0)) + 1;
        for (const LabelEntry& e : hv.labels.entries) size = std::max(size, e.value + 1);
        size = std::min(size, kMaxLabels);
        layer.labels = labelRgba(hv.labels, size, vo.labelHide, vo.labelOpacity);
        if (!vo.labelTable.empty()) {
            std::vector<int> missing;
            for (int v = 1; v < kMaxLabels; ++v)
                if (!d.labels.empty() &&
                    (d.labels[static_cast<std::size_t>(v / 8)] >> (v % 8) & 1) &&
                    !hv.labels.find(v))
                    missing.push_back(v);
            if (!missing.empty()) {
                std::string list;
                for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 8); ++k)
                    list += fmt(k ? ", " : "", missing[k]);
                logWarning(fmt(vo.labelTable, ": ", missing.size(), " label value",
                               missing.size() > 1 ? "s" : "", " of ", vo.volume,
                               " not in the table (", list, missing.size() > 8 ? ", …" : "",
                               "): drawn in generated colours"));
            }
        }
    }
    if (vo.weightBy >= 0) {
        // The map spans its points' values (clamped beyond, as opacity maps are).
        layer.weightMin = hv.weight.front().x;
        layer.weightMax = std::max(hv.weight.back().x, layer.weightMin + 1e-12);
        layer.weight.resize(kWeightTableSize);
        for (int k = 0; k < kWeightTableSize; ++k)
            layer.weight[static_cast<std::size_t>(k)] = static_cast<float>(
                evaluateOpacity(hv.weight, layer.weightMin + (layer.weightMax - layer.weightMin) *
                                                                 k / (kWeightTableSize - 1)));
    }
    if (vo.style.gradientOpacity && !vo.label)
        layer.gradientOpacity = resolveGradientOpacity(vo, layer.tf, host.volume);
    if (vo.temporal) {
        // The colour ramps to the temporal colour over [0, colour max]; the table spans that,
        // the band's upper end and the opacity map's last point, whichever is largest.
        double colourMax = vo.temporalRateMax > 0.0 ? vo.temporalRateMax : 0.25 * (d.max - d.min);
        if (!(colourMax > 0.0)) colourMax = 1.0;
        layer.rateMax = colourMax;
        if (vo.temporalBand) layer.rateMax = std::max(layer.rateMax, 1.25 * vo.temporalBand->y);
        if (!hv.temporalOpacity.empty())
            layer.rateMax = std::max(layer.rateMax, hv.temporalOpacity.back().x);
        layer.temporal.resize(kWeightTableSize);
        for (int k = 0; k < kWeightTableSize; ++k) {
            const double r = layer.rateMax * k / (kWeightTableSize - 1);
            double opacity = 1.0;
            if (!hv.temporalOpacity.empty()) {
                opacity = evaluateOpacity(hv.temporalOpacity, r);
            } else if (vo.temporalBand) {
                // Inside the band 1, outside 0, with edges a table entry wide.
                const double lo = vo.temporalBand->x, hi = vo.temporalBand->y;
                const double edge = layer.rateMax / (kWeightTableSize - 1);
                opacity =
                    std::clamp(std::min((r - lo) / edge + 1.0, (hi - r) / edge + 1.0), 0.0, 1.0);
            }
            layer.temporal[static_cast<std::size_t>(k)] = glm::vec2(
                static_cast<float>(std::min(r / colourMax, 1.0)), static_cast<float>(opacity));
        }
    }
    return layer;
}

}  // namespace

Scene resolveScene(HostState& host, const std::vector<VolumeData>& data) {
    Scene scene;
    KDSWAP_CHECK_EQ(data.size(), host.volumes.size());
    if (host.fused())
        for (int i = 0; i < static_cast<int>(host.volumes.size()); ++i)
            scene.layers.push_back(resolveLayer(host, i, data));
    defaultTransferFunction(host.volumes[0], data[0]);
    scene.tf = TransferFunction(host.volumes[0].tfSpec);
    const RenderOptions& o = host.options;
    scene.baseCamera = resetCamera(host.volume.worldBox(), o.camera, o.cameraGiven);
    validateCamera(scene.baseCamera, "camera");
    if (o.first().style.gradientOpacity)
        scene.gradientOpacity = resolveGradientOpacity(o.first(), scene.tf, host.volume);
    return scene;
}

namespace {

// The parts of a style that depend on the data and the view: gradients are measured against
// the transfer function's range per voxel (below 0.1% of it a sample has no normal;
// silhouettes are full at 10% unless the user said otherwise), and depth cueing spans the
// scene's box in this frame's view unless a range was given.
void resolveStyle(const HostState& host, const TransferFunction& tf, bool depthCueRangeGiven,
                  const RenderParams& p, VolumeStyle& style, float& gradientEpsilon) {
    const double perVoxel = (tf.rangeMax() - tf.rangeMin()) / smallestSpacing(host.volume);
    gradientEpsilon = static_cast<float>(1e-3 * perVoxel);
    if (!(style.silhouettes.gradient > 0.0f))
        style.silhouettes.gradient = static_cast<float>(0.1 * perVoxel);
    if (style.depthCue.enabled && !depthCueRangeGiven) {
        const CameraFrame f = cameraFrame(p.camera, double(p.width) / p.height);
        const Box3d box = host.volume.worldBox();
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (int i = 0; i < 8; ++i) {
            const double t = f.depthOf(box.corner(i));
            lo = std::min(lo, t), hi = std::max(hi, t);
        }
        if (!f.orthographic) lo = std::max(lo, 0.0);
        style.depthCue.near = static_cast<float>(lo);
        style.depthCue.far = static_cast<float>(std::max(hi, lo + 1e-6));
    }
}

}  // namespace

RenderParams frameParams(const HostState& host, const Scene& scene, int frame) {
    const RenderOptions& o = host.options;
    const TransferFunction& tf = scene.tf;
    RenderParams p;
    p.command = FrameCommand::Render;
    p.frame = frame;
    p.width = o.width;
    p.height = o.height;
    p.camera = azimuth(scene.baseCamera, o.orbitDegrees * frame / o.frames);
    const glm::dvec3 sp = glm::abs(host.volume.spacing);
    p.sampleDistance = o.sampleDistance.value_or(std::min({sp.x, sp.y, sp.z}));
    p.opacityUnitDistance = o.opacityUnitDistance.value_or((sp.x + sp.y + sp.z) / 3.0);
    p.layers[0].tfRangeMin = tf.rangeMin();
    p.layers[0].tfRangeMax = tf.rangeMax();
    p.withDepth = o.depth;
    p.depthThreshold = o.depthThreshold;
    p.method = o.method;
    p.classification = o.classification;
    p.earlyTermination = o.earlyTermination;
    p.emptySpaceSkipping = o.emptySpaceSkipping;
    p.occlusionPass = o.occlusionPass;
    p.layers[0].style = o.first().style;
    p.clip = o.clip;

    resolveStyle(host, tf, o.first().depthCueRangeGiven, p, p.layers[0].style,
                 p.layers[0].gradientEpsilon);
    // Every series shows step time + frame·timePerFrame, round its steps.
    for (int i = 0; i < o.volumeCount(); ++i) {
        const int steps = host.volumes[static_cast<std::size_t>(i)].steps;
        p.timeStep[i] = static_cast<int>(
            (o.volumes[i].time + static_cast<long long>(frame) * o.timePerFrame) % steps);
    }
    if (p.layers[0].style.gradientOpacity)
        p.layers[0].style.gradientOpacityMax = static_cast<float>(scene.gradientOpacity.max);
    if (host.fused()) {
        p.fused = true;
        p.volumeCount = static_cast<int>(host.volumes.size());
        p.fusion = o.fusion;
        // Several volumes are fused with post-classification unless told otherwise (and
        // validateStyle refuses pre for them).
        p.classification = Classification::Post;
        for (int i = 0; i < p.volumeCount; ++i) {
            const VolumeOptions& vo = o.volumes[i];
            const LayerScene& ls = scene.layers[static_cast<std::size_t>(i)];
            VolumeLayer& layer = p.layers[i];
            layer.label = vo.label;
            layer.visible = vo.visible;
            layer.tfRangeMin = vo.label ? 0.0 : ls.tf.rangeMin();
            layer.tfRangeMax = vo.label ? static_cast<double>(ls.labels.size()) : ls.tf.rangeMax();
            layer.weightBy = vo.weightBy;
            layer.weightMin = ls.weightMin;
            layer.weightMax = ls.weightMax;
            layer.temporal = vo.temporal;
            layer.rateMax = ls.rateMax;
            layer.temporalColour = vo.temporalColour;
            layer.style = vo.style;
            // A label map's shading follows its labelled region, an indicator of 0 to 1.
            const TransferFunction unit(
                TransferFunctionSpec{"indicator",
                                     ColorSpace::RGB,
                                     {{0.0, glm::dvec3(0.0)}, {1.0, glm::dvec3(1.0)}},
                                     {}});
            resolveStyle(host, vo.label ? unit : ls.tf, vo.depthCueRangeGiven, p, layer.style,
                         layer.gradientEpsilon);
            layer.style.gradientOpacity = vo.style.gradientOpacity && !vo.label;
            if (layer.style.gradientOpacity)
                layer.style.gradientOpacityMax = static_cast<float>(ls.gradientOpacity.max);
        }
    }
    // Caps: the most opaque class of the transfer function is solid.
    float maxAlpha = 0.0f;
    for (const glm::vec4& e : tf.table()) maxAlpha = std::max(maxAlpha, e.a);
    p.clip.capGain = maxAlpha > 0.0f ? 1.0f / maxAlpha : 1.0f;
    return p;
}

FrameMessage frameMessage(const HostState& host, const Scene& scene, int frame) {
    FrameMessage message;
    message.params = frameParams(host, scene, frame);
    message.transferTable = scene.tf.table();
    // One volume's gradient-opacity table (a fused frame's are per layer, below).
    if (!message.params.fused && message.params.layers[0].style.gradientOpacity)
        message.gradientOpacity = scene.gradientOpacity;
    for (int i = 0; message.params.fused && i < message.params.volumeCount; ++i) {
        const LayerScene& layer = scene.layers[static_cast<std::size_t>(i)];
        message.layerTables.push_back(message.params.layers[i].label ? layer.labels
                                                                     : layer.tf.table());
        message.weightTables.push_back(layer.weight);
        message.temporalTables.push_back(layer.temporal);
        message.gradientTables.push_back(message.params.layers[i].style.gradientOpacity
                                             ? layer.gradientOpacity.table
                                             : std::vector<float>{});
    }
    return message;
}

}  // namespace kdswap::host
