// The control source (see control_source.h).
#include "host/control_source.h"

#include "host/batch_source.h"
#include "host/scene_file.h"
#include "host/scene_parameters.h"
#include "host/scene_writer.h"
#include "src/json_fields.h"
#include "src/log.h"
#include "src/parse.h"
#include "src/volume_parameters.h"

namespace kdswap::host {
namespace {

Json vec(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

// A transfer function as a ParaView preset object: what the viewer's editor changes and sends
// back.
Json presetJson(const TransferFunctionSpec& spec) {
    static const char* spaces[] = {"RGB", "Lab", "HSV", "Diverging"};
    Json rgb = Json::array(), points = Json::array();
    for (const ColorPoint& c : spec.colors)
        for (double v : {c.x, c.rgb.r, c.rgb.g, c.rgb.b}) rgb.push_back(v);
    for (const OpacityPoint& o : spec.opacities)
        for (double v : {o.x, o.opacity, o.midpoint, o.sharpness}) points.push_back(v);
    Json j = {{"Name", spec.name},
              {"ColorSpace", spaces[static_cast<int>(spec.colorSpace)]},
              {"RGBPoints", rgb}};
    if (!points.empty()) j["Points"] = points;
    return j;
}

// What a running session cannot change per volume: whether it is a label map, and whether the
// frames take the fused sample (the render ranks set both up with the data).
void checkFixed(const HostState& before, const HostState& after) {
    for (int i = 0; i < before.options.volumeCount(); ++i)
        if (before.options.volumes[i].label != after.options.volumes[i].label)
            throw Error(fmt("control: volume ", i + 1, ".label: whether a volume is a label map ",
                            "is fixed when the session starts"));
    if (before.fused() != after.fused())
        throw Error(
            "control: visible: a lone volume started visible renders without the fused "
            "sample and cannot be hidden (start it with --hidden, or beside another volume)");
}

}  // namespace

std::string saveFolder(const RenderOptions& o) {
    const auto slash = o.out.find_last_of('/');
    return slash == std::string::npos ? "." : o.out.substr(0, slash == 0 ? 1 : slash);
}

Json sessionState(const Session& session) {
    const RenderOptions& o = session.host.options;
    Json list = Json::array();
    for (int i = 0; i < o.volumeCount(); ++i) {
        const VolumeOptions& v = o.volumes[i];
        const HostVolume& hv = session.host.volumes[static_cast<std::size_t>(i)];
        const VolumeData& d = session.data[static_cast<std::size_t>(i)];
        Json volume = {{"path", v.volume},         {"label", v.label},
                       {"visible", v.visible},     {"time", v.time},
                       {"steps", hv.steps},        {"range", Json::array({d.min, d.max})},
                       {"histogram", d.histogram}, {"style", viewerStyleState(v)}};
        if (!v.label) volume["transfer_function"] = presetJson(hv.tfSpec);
        list.push_back(volume);
    }
    const RenderParams p = frameParams(session.host, session.scene, 0);
    const Box3d box = session.host.volume.worldBox();
    Json state = viewerSceneState(o, p);
    state["camera"] = cameraJson(session.scene.baseCamera);
    state["volumes"] = list;
    state["box"] = {{"lo", vec(box.lo)}, {"hi", vec(box.hi)}};
    return state;
}

Json applyControl(Session& session, const ControlCommand& c) {
    const int volumes = session.host.options.volumeCount();
    if (c.kind == ControlKind::Get) return sessionState(session);
    if (c.kind == ControlKind::SaveScene) {
        // The session as a scene: `kdswap render|serve --scene FILE` starts it again.
        const std::string path = saveFolder(session.host.options) + "/" + c.file;
        writeSceneFile(path, session.host.options, session.scene.baseCamera);
        return {{"path", path}};
    }
    HostState candidate = session.host;
    RenderOptions& o = candidate.options;
    const std::string cwd = ".";
    switch (c.kind) {
        case ControlKind::Set:
            applySceneJson(c.body, "control: set.scene", cwd, o);
            break;
        case ControlKind::Volume: {
            if (c.volume >= volumes)
                throw Error(fmt("control: volume ", c.volume + 1, ": the session has ", volumes,
                                " volume", volumes > 1 ? "s" : ""));
            applySceneVolumeJson(c.body, fmt("control: volume ", c.volume + 1), cwd,
                                 o.volumes[c.volume]);
            break;
        }
        case ControlKind::Camera: {
            Camera cam = session.scene.baseCamera;
            if (c.reset) {
                o.cameraGiven = {};
                cam = resetCamera(candidate.volume.worldBox(), o.camera, o.cameraGiven);
            }
            if (!c.body.empty()) {
                RenderOptions absolute;
                absolute.camera = cam;
                applySceneJson(Json{{"camera", c.body}}, "control: camera", cwd, absolute);
                cam = absolute.camera;
            }
            if (c.azimuth != 0.0) cam = azimuth(cam, c.azimuth);
            if (c.elevation != 0.0) cam = elevation(cam, c.elevation);
            if (c.zoom != 1.0) cam = dolly(cam, c.zoom);
            if (c.panX != 0.0 || c.panY != 0.0) cam = pan(cam, c.panX, c.panY);
            validateCamera(cam, "control: camera");
            // Nothing the scene resolves depends on the camera (depth cueing follows it per
            // frame): no tables to read again on every move of a drag.
            session.host.options.camera = cam;
            session.host.options.cameraGiven = {true, true, true, true};
            session.scene.baseCamera = cam;
            return {{"camera", cameraJson(cam)}};
        }
        case ControlKind::Time: {
            // One volume, or every time series.
            if (c.volume >= volumes)
                throw Error(fmt("control: time.volume ", c.volume + 1, ": the session has ",
                                volumes, " volume", volumes > 1 ? "s" : ""));
            int series = 0;
            for (int i = 0; i < volumes; ++i) {
                const int steps = candidate.volumes[static_cast<std::size_t>(i)].steps;
                if (c.volume >= 0 ? i != c.volume : steps < 2) continue;
                if (c.step >= steps)
                    throw Error(fmt("control: time.step ", c.step, ": volume ", i + 1, " has ",
                                    steps, " step", steps > 1 ? "s" : "", ", expected 0 to ",
                                    steps - 1));
                o.volumes[i].time = c.step;
                ++series;
            }
            if (series == 0) throw Error("control: time: no volume is a time series");
            // The steps travel per frame (RenderParams::timeStep): nothing to resolve.
            session.host = std::move(candidate);
            return Json::object();
        }
        default:
            KDSWAP_CHECK(false);
    }
    // Checked as a new scene would be, then swapped in whole.
    validateOptions(o);
    checkFixed(session.host, candidate);
    // The files only the changed volume names (its transfer function, label table, maps) are
    // read again; `set` names the first volume's transfer function alone.
    for (int i = 0; i < volumes; ++i)
        if (c.kind == ControlKind::Volume ? i == c.volume
                                          : i == 0 && c.body.contains("transfer_function"))
            loadVolumeTables(o.volumes[i], candidate.volumes[static_cast<std::size_t>(i)]);
    Scene scene = resolveScene(candidate, session.data);
    session.host = std::move(candidate);
    session.scene = std::move(scene);
    return Json::object();
}

FrameSource::Load prepareLoad(const Session& session, const ControlCommand& c) {
    const RenderOptions& now = session.host.options;
    RenderOptions o = sessionOptions(now);
    const std::string folder = saveFolder(now);
    if (c.body.empty()) {
        o.sceneFile = folder + "/" + c.file;
        applySceneFile(o.sceneFile, o);
    } else {
        applySceneJson(c.body, "load_scene.scene", folder, o);
    }
    o.out = now.out;  // saves stay in the session's output folder
    FrameSource::Load load;
    load.brick = hostSetup(o, load.host).brick;
    return load;
}

ControlSource::ControlSource(const std::string& spec) : stream_(spec) {}

FrameSource::Load ControlSource::takeLoad() {
    KDSWAP_CHECK(load_.has_value());
    Load load = std::move(*load_);
    load_.reset();
    return load;
}

void ControlSource::loaded(const Session& session, const std::string& error) {
    KDSWAP_CHECK(pending_.has_value());
    const Pending p = *pending_;
    pending_.reset();
    stream_.reply(p.line, error.empty() ? controlReply(p.command.id, sessionState(session))
                                        : controlError(p.command.id, error));
}

std::optional<FrameMessage> ControlSource::next(Session& session) {
    for (;;) {
        std::optional<ControlStream::Line> line = stream_.next();
        if (!line) return std::nullopt;  // the input ended
        Json id;
        try {
            if (line->bytes > kMaxTableMessage)
                throw Error(fmt("control: message of ", line->bytes, " bytes: expected at most ",
                                kMaxTableMessage));
            const ControlCommand c = parseControlCommand(line->text, &id);
            if (c.kind == ControlKind::Quit) {
                stream_.reply(*line, controlReply(id, Json::object()));
                return std::nullopt;
            }
            if (c.kind == ControlKind::LoadScene) {
                load_ = prepareLoad(session, c);  // throws before anything changes
                pending_ = Pending{*line, c};
                FrameMessage m;
                m.params.command = FrameCommand::Load;
                return m;
            }
            if (c.kind == ControlKind::Render || c.kind == ControlKind::Save) {
                pending_ = Pending{*line, c};
                FrameMessage m = frameMessage(session.host, session.scene, 0);
                m.params.frame = frames_++;
                m.params.preview = c.preview;
                return m;
            }
            stream_.reply(*line, controlReply(id, applyControl(session, c)));
        } catch (const Error& e) {
            stream_.reply(*line, controlError(id, e.what()));
        }
    }
}

std::string ControlSource::deliver(const Session& session, const FrameMessage& message,
                                   const comp::Frame& frame, const FrameStats& stats) {
    KDSWAP_CHECK(pending_.has_value());
    const Pending p = *pending_;
    pending_.reset();
    Json fields = {{"frame", message.params.frame},
                   {"seconds", stats.totalSeconds},
                   {"size", Json::array({frame.width, frame.height})}};
    if (p.command.kind == ControlKind::Save) {
        // A failed save is the command's error, not the session's.
        const std::string path = saveFolder(session.host.options) + "/" + p.command.file;
        std::string error = writer_.submit(path, frame, writeOptions(session.host.options));
        if (error.empty()) error = writer_.finish();
        if (!error.empty()) {
            stream_.reply(p.line, controlError(p.command.id, error));
            return {};
        }
        fields["path"] = path;
    }
    stream_.reply(p.line, controlReply(p.command.id, fields));
    return {};
}

}  // namespace kdswap::host
