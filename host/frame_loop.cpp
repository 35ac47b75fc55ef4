// The host's side of every frame (see frame_loop.h).
#include "host/frame_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "host/frame_source.h"
#include "host/stats.h"
#include "host/stop_signals.h"
#include "src/fault_injection.h"
#include "src/log.h"
#include "src/projection.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string runMetadata(const Session& session, int worldSize, int renderRanks) {
    const HostState& s = session.host;
    const RenderOptions& o = s.options;
    nlohmann::json meta = {
        {"ranks", worldSize},
        {"render_ranks", renderRanks},
        {"volume", o.first().volume},
        {"dims", {s.volume.dims.x, s.volume.dims.y, s.volume.dims.z}},
        {"size", {o.width, o.height}},
        {"brick_res",
         o.brickRes.native ? nlohmann::json("native") : nlohmann::json(o.brickRes.res)},
        {"compositing", o.sharedFrames ? "shared window" : "messages"},
        {"method", methodName(o.method)},
        {"classification", classificationName(o.classification)},
        {"projection", projectionName(o.first().style.projection)},
        {"shading", shadingName(o.first().style.shading)},
        {"load_s", session.loadSeconds},
    };
    return meta.dump();
}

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
    p.tfRangeMin = tf.rangeMin();
    p.tfRangeMax = tf.rangeMax();
    p.withDepth = o.depth;
    p.depthThreshold = o.depthThreshold;
    p.method = o.method;
    p.classification = o.classification;
    p.earlyTermination = o.earlyTermination;
    p.emptySpaceSkipping = o.emptySpaceSkipping;
    p.occlusionPass = o.occlusionPass;
    p.style = o.first().style;
    p.clip = o.clip;

    resolveStyle(host, tf, o.first().depthCueRangeGiven, p, p.style, p.gradientEpsilon);
    // Every series shows step time + frame·timePerFrame, round its steps.
    for (int i = 0; i < o.volumeCount(); ++i) {
        const int steps = host.volumes[static_cast<std::size_t>(i)].steps;
        p.timeStep[i] = static_cast<int>(
            (o.volumes[i].time + static_cast<long long>(frame) * o.timePerFrame) % steps);
    }
    if (p.style.gradientOpacity)
        p.style.gradientOpacityMax = static_cast<float>(scene.gradientOpacity.max);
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
    if (message.params.style.gradientOpacity) message.gradientOpacity = scene.gradientOpacity;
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

namespace {

// A source's Load: the new scene's bricks on every render rank and the session made of them;
// when they do not load, or the scene does not resolve with their data, the session's own
// bricks are loaded again (false: those failed too, and the run ends). The source hears how it
// went.
bool loadScene(const comp::Communicator& world, Session& session, FrameSource& source,
               std::unique_ptr<node::RenderRank>& local, const comp::Communicator* localComm,
               node::FrameTables& tables) {
    FrameSource::Load load = source.takeLoad();
    std::string error;
    std::vector<VolumeData> data;
    const auto started = Clock::now();
    if (node::loadBricks(world, kHost, localComm, local, load.brick, &error, &data)) {
        try {
            Scene scene = resolveScene(load.host, data);
            session = Session{std::move(load.host), std::move(scene), std::move(data), load.brick,
                              secondsSince(started)};
            source.loaded(session, {});
            return true;
        } catch (const Error& e) {
            error = e.what();
        }
    }
    FrameMessage again;
    again.params.command = FrameCommand::Load;
    node::FrameWatch ready(world, kHost, -1, 0.0);  // the render ranks' report at their loop's top
    node::exchangeFrame(world, kHost, again, tables);
    std::string restore;
    if (!node::loadBricks(world, kHost, localComm, local, session.brick, &restore, &data)) {
        logError(fmt("load_scene: ", error,
                     "; the session's own volumes did not load again: ", restore));
        return false;
    }
    source.loaded(session, error);
    return true;
}

}  // namespace

int runHostLoop(const comp::Communicator& world, Session& session, FrameSource& source,
                std::unique_ptr<node::RenderRank>& local, const comp::Communicator* localComm,
                node::FrameBuffers& buffers, int status, std::string* lastFailure) {
    const int renderRanks = world.size() == 1 ? 1 : world.size() - 1;
    // Every frame's stats for --stats, else the last ones for the closing summary.
    FrameHistory frames(!session.host.options.stats.empty());
    node::FrameTables tables;
    int exitCode = 0;
    for (;;) {
        const double cpuStart = processCpuSeconds();
        RankFrameTimes times;
        times.phases.fill(std::numeric_limits<double>::quiet_NaN());

        // Take input, update the parameters, broadcast them with the tables.
        FrameMessage message;
        if (status != 0) {
            message.params.command = FrameCommand::Abort;
        } else if (std::optional<FrameMessage> next = source.next(session)) {
            message = std::move(*next);
        } else if (stopRequested() && !source.interactive()) {
            // An interrupted batch: every rank stops here and the run fails.
            logError(fmt("interrupted by ", stopSignalName(), " after ", frames.count(),
                         " complete frame", frames.count() == 1 ? "" : "s"));
            message.params.command = FrameCommand::Abort;
        } else {
            message.params.command = FrameCommand::Quit;
        }
        // The fault points of the tests (src/fault_injection.h), at frame `frames.count()`.
        const int frame = static_cast<int>(frames.count());
        const auto fault = [&](int phase) { return faultPoint(kHost, phase, frame); };
        if (message.params.command == FrameCommand::Render) {
            if (const std::string f = fault(kBroadcast); !f.empty()) {
                logError(f);
                message.params.command = FrameCommand::Abort;
            }
        }
        // The frame starts once its input is taken: an interactive source's wait for the user
        // is not the frame's time.
        const auto frameStart = Clock::now();
        auto t = frameStart;
        node::FrameWatch watch(world, kHost, frame, session.host.options.frameTimeout);
        message.params.command =
            node::exchangeFrame(world, kHost, message, tables, &watch).params.command;
        times.phases[kBroadcast] = secondsSince(t);
        if (message.params.command == FrameCommand::Load) {
            if (loadScene(world, session, source, local, localComm, tables)) continue;
            exitCode = 1;
            break;
        }
        if (message.params.command != FrameCommand::Render) {
            exitCode = message.params.command == FrameCommand::Quit ? 0 : 1;
            break;
        }
        watch.expectFrame();
        buffers.prepare(world, message.params);

        // Render and composite (here only when the host is the one render rank).
        std::string failure;
        comp::CompositeResult piece;
        if (local) {
            node::PhaseHooks hooks;
            hooks.before = fault;
            piece = local->renderAndComposite(message, buffers, kHost, times, failure, hooks);
        } else {
            // The watchdog: each render rank's reports that it rendered and composited.
            watch.await(node::kFrameReports);
        }
        if (failure.empty()) failure = fault(kGather);

        // Deliver: the pieces into the host's frame, every rank agrees, timings come in.
        std::vector<RankFrameTimes> all;
        times.cpuSeconds = processCpuSeconds() - cpuStart;
        if (!node::finishFrame(world, kHost, piece, buffers, failure, times, &all)) {
            exitCode = 1;
            break;
        }
        t = Clock::now();
        comp::Frame& composited = buffers.frame();
        glm::vec4* pixels = reinterpret_cast<glm::vec4*>(composited.color.data());
        const std::size_t count = static_cast<std::size_t>(composited.width) * composited.height;
        if (message.params.fused && message.params.style.projection != Projection::Composite)
            classifyFusedProjected(message, pixels, count);
        else
            classifyProjected(message.params.style.projection, pixels, count, session.scene.tf);
        FrameStats stats = summarise(message.params.frame, secondsSince(frameStart), all);
        std::string error = fault(kWrite);
        if (error.empty()) error = source.deliver(session, message, composited, stats);
        if (!error.empty()) {
            logError(error);
            status = 1;
        }
        all[kHost].phases[kWrite] = secondsSince(t);
        all[kHost].cpuSeconds = processCpuSeconds() - cpuStart;
        frames.add(summarise(message.params.frame, secondsSince(frameStart), all));
        if (!session.host.options.quiet) logInfo(formatFrameLine(frames.last()));
    }

    const HostState& host = session.host;
    const RenderOptions& o = host.options;
    const std::string lastWrite = source.finish();
    if (exitCode == 0 && !lastWrite.empty()) *lastFailure = lastWrite;
    if (exitCode == 0 && lastWrite.empty()) {
        logInfo(fmt(formatRunSummary(frames), "; bricks loaded in ",
                    std::round(session.loadSeconds * 100.0) / 100.0, " s"));
        if (!o.stats.empty()) {
            try {
                writeStatsJson(o.stats, frames, runMetadata(session, world.size(), renderRanks));
            } catch (const Error& e) {
                *lastFailure = e.what();
            }
        }
    }
    return exitCode;
}

}  // namespace kdswap::host
