// The host's side of every frame (see frame_loop.h).
#include "host/frame_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "host/image_writer.h"
#include "host/stats.h"
#include "src/log.h"
#include "src/projection.h"

namespace kdswap::host {
namespace {

constexpr int kHost = 0;

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string runMetadata(const HostState& s, int worldSize, int renderRanks) {
    const RenderOptions& o = s.options;
    nlohmann::json meta = {
        {"ranks", worldSize},
        {"render_ranks", renderRanks},
        {"volume", o.volume},
        {"dims", {s.volume.dims.x, s.volume.dims.y, s.volume.dims.z}},
        {"size", {o.width, o.height}},
        {"brick_res",
         o.brickRes.native ? nlohmann::json("native") : nlohmann::json(o.brickRes.res)},
        {"compositing", o.sharedFrames ? "shared window" : "messages"},
        {"method", methodName(o.method)},
        {"classification", classificationName(o.classification)},
        {"projection", projectionName(o.style.projection)},
        {"shading", shadingName(o.style.shading)},
    };
    return meta.dump();
}

double smallestSpacing(const VolumeInfo& v) {
    const glm::dvec3 s = glm::abs(v.spacing);
    return std::min({s.x, s.y, s.z});
}

}  // namespace

Scene resolveScene(HostState& host, double dataMin, double dataMax) {
    Scene scene;
    if (!host.tfGiven) {
        double lo = dataMin, hi = dataMax;
        if (!(lo < hi)) hi = lo + 1.0;
        host.tfSpec.name = "grey ramp";
        host.tfSpec.colors = {{lo, glm::dvec3(0.0)}, {hi, glm::dvec3(1.0)}};
    }
    scene.tf = TransferFunction(host.tfSpec);
    const RenderOptions& o = host.options;
    scene.baseCamera = resetCamera(host.volume.worldBox(), o.camera, o.cameraGiven);
    validateCamera(scene.baseCamera, "camera");
    if (o.style.gradientOpacity) {
        // Presets scale with the transfer function's range per smallest voxel spacing.
        const double scale =
            0.1 * (scene.tf.rangeMax() - scene.tf.rangeMin()) / smallestSpacing(host.volume);
        if (!o.gradientOpacityJson.empty()) {
            const auto points = parseOpacityPoints(o.gradientOpacityJson, o.gradientOpacityWhat);
            validateGradientPoints(points, o.gradientOpacityWhat);
            scene.gradientOpacity = makeGradientOpacity(points);
        } else {
            scene.gradientOpacity =
                readGradientOpacity(o.gradientOpacity, scale, o.gradientOpacityWhat);
        }
    }
    return scene;
}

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
    p.style = o.style;
    p.clip = o.clip;

    // Gradients are measured against the transfer function's range per voxel: below 0.1% of it
    // a sample has no normal; silhouettes are full at 10% unless the user said otherwise.
    const double perVoxel = (tf.rangeMax() - tf.rangeMin()) / smallestSpacing(host.volume);
    p.gradientEpsilon = static_cast<float>(1e-3 * perVoxel);
    if (!(p.style.silhouettes.gradient > 0.0f))
        p.style.silhouettes.gradient = static_cast<float>(0.1 * perVoxel);
    if (p.style.gradientOpacity)
        p.style.gradientOpacityMax = static_cast<float>(scene.gradientOpacity.max);
    // Depth cueing spans the volume's box in this frame's view unless a range was given.
    if (p.style.depthCue.enabled && !o.depthCueRangeGiven) {
        const CameraFrame f = cameraFrame(p.camera, double(p.width) / p.height);
        const Box3d box = host.volume.worldBox();
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (int i = 0; i < 8; ++i) {
            const double t = f.depthOf(box.corner(i));
            lo = std::min(lo, t), hi = std::max(hi, t);
        }
        if (!f.orthographic) lo = std::max(lo, 0.0);
        p.style.depthCue.near = static_cast<float>(lo);
        p.style.depthCue.far = static_cast<float>(std::max(hi, lo + 1e-6));
    }
    // Caps: the most opaque class of the transfer function is solid.
    float maxAlpha = 0.0f;
    for (const glm::vec4& e : tf.table()) maxAlpha = std::max(maxAlpha, e.a);
    p.clip.capGain = maxAlpha > 0.0f ? 1.0f / maxAlpha : 1.0f;
    return p;
}

int runHostLoop(const comp::Communicator& world, HostState& host, const Scene& scene,
                node::RenderRank* local, node::FrameBuffers& buffers, int status,
                std::string* lastFailure) {
    const RenderOptions& o = host.options;
    const int renderRanks = world.size() == 1 ? 1 : world.size() - 1;
    std::vector<FrameStats> frames;
    int exitCode = 0;
    ImageWriter writer;
    for (int frame = 0;; ++frame) {
        const auto frameStart = Clock::now();
        const double cpuStart = processCpuSeconds();
        RankFrameTimes times;
        times.phases.fill(std::numeric_limits<double>::quiet_NaN());

        // Take input, update the parameters, broadcast them with the tables.
        FrameMessage message;
        if (status != 0) {
            message.params.command = FrameCommand::Abort;
        } else if (frame >= o.frames) {
            message.params.command = FrameCommand::Quit;
        } else {
            message.params = frameParams(host, scene, frame);
            message.transferTable = scene.tf.table();
            if (message.params.style.gradientOpacity)
                message.gradientOpacity = scene.gradientOpacity;
        }
        auto t = Clock::now();
        node::exchangeFrame(world, kHost, message);
        times.phases[kBroadcast] = secondsSince(t);
        if (message.params.command != FrameCommand::Render) {
            exitCode = message.params.command == FrameCommand::Quit ? 0 : 1;
            break;
        }
        buffers.prepare(world, message.params);

        // Render and composite (here only when the host is the one render rank).
        std::string failure;
        comp::CompositeResult piece;
        if (local)
            piece = local->renderAndComposite(message, buffers, kHost, times.phases, failure);

        // Deliver: the pieces into the host's frame, every rank agrees, timings come in.
        std::vector<RankFrameTimes> all;
        times.cpuSeconds = processCpuSeconds() - cpuStart;
        if (!node::finishFrame(world, kHost, piece, buffers, failure, times, &all)) {
            exitCode = 1;
            break;
        }
        t = Clock::now();
        comp::Frame& composited = buffers.frame();
        classifyProjected(message.params.style.projection,
                          reinterpret_cast<glm::vec4*>(composited.color.data()),
                          static_cast<std::size_t>(composited.width) * composited.height, scene.tf);
        WriteOptions w;
        w.background = o.background;
        w.exrPixel = o.exrPixel;
        w.exrDepth = o.depth;
        // Written behind the next frame; a failed write shows here one frame later, and the
        // next frame's message tells every rank to stop.
        const std::string error = writer.submit(framePath(o.out, frame, o.frames), composited, w);
        if (!error.empty()) {
            logError(error);
            status = 1;
        }
        all[kHost].phases[kWrite] = secondsSince(t);
        all[kHost].cpuSeconds = processCpuSeconds() - cpuStart;
        frames.push_back(summarise(frame, secondsSince(frameStart), all));
        if (!o.quiet) logInfo(formatFrameLine(frames.back()));
    }

    const std::string lastWrite = writer.finish();
    if (exitCode == 0 && !lastWrite.empty()) *lastFailure = lastWrite;
    if (exitCode == 0 && lastWrite.empty()) {
        logInfo(formatRunSummary(frames));
        if (!o.stats.empty()) {
            try {
                writeStatsJson(o.stats, frames, runMetadata(host, world.size(), renderRanks));
            } catch (const Error& e) {
                *lastFailure = e.what();
            }
        }
    }
    return exitCode;
}

}  // namespace kdswap::host
