// The viewer source (see viewer_source.h).
#include "host/viewer_source.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "compositor/frame_convert.h"
#include "host/batch_source.h"
#include "host/control_source.h"
#include "host/stop_signals.h"
#include "src/log.h"

namespace kdswap::host {
namespace {

using Json = nlohmann::json;
std::string readPage(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt("serve: cannot read the viewer page ", path));
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

WebServer::Options serverOptions(const ServeOptions& o, const std::string& token,
                                 const std::string& pagePath) {
    WebServer::Options w;
    w.bind = o.bind;
    w.port = o.port;
    w.token = token;
    w.page = readPage(pagePath);
    return w;
}

}  // namespace

ViewerSource::ViewerSource(const ServeOptions& options, const std::string& pagePath)
    : options_(options), token_(randomToken()), server_(serverOptions(options, token_, pagePath)) {
    // On a line of its own, as Jupyter prints it: the one way in.
    std::printf("http://%s:%d/?token=%s\n", options.bind.c_str(), server_.port(), token_.c_str());
    std::fflush(stdout);
}

bool ViewerSource::handle(Session& session, const WebServer::Event& e) {
    using Kind = WebServer::Event::Kind;
    if (e.kind == Kind::Joined) {
        everJoined_ = true;
        const Json hello = {
            {"type", "hello"}, {"controls", e.controls}, {"state", sessionState(session)}};
        server_.send(e.client, hello.dump(-1, ' ', false, Json::error_handler_t::replace));
        dirty_ = true;  // a frame for the newcomer
        return true;
    }
    if (e.kind == Kind::Left) return !(options_.exitWhenIdle && server_.clients() == 0);
    Json id;
    try {
        const ControlCommand c = parseControlCommand(e.text, &id);
        if (!e.controls && c.kind != ControlKind::Get)
            throw Error("control: another tab controls this session; this one watches");
        switch (c.kind) {
            case ControlKind::Quit:
                server_.send(e.client, controlReply(id, Json::object()));
                return false;
            case ControlKind::Render:
                server_.send(e.client, controlReply(id, Json::object()));
                dirty_ = true;
                lastInput_ = Clock::now() - kRefine;  // full quality at once
                break;
            case ControlKind::Save:
                save_ = Save{e.client, c};
                break;
            default: {
                const Json reply = applyControl(session, c);
                server_.send(e.client, controlReply(id, reply));
                if (c.kind != ControlKind::Get && c.kind != ControlKind::SaveScene) {
                    dirty_ = true;
                    lastInput_ = Clock::now();
                }
            }
        }
    } catch (const Error& error) {
        server_.send(e.client, controlError(id, error.what()));
    }
    return true;
}

std::optional<FrameMessage> ViewerSource::next(Session& session) {
    for (;;) {
        if (stopRequested()) return std::nullopt;
        // Wait for input, or until the picture at rest is due.
        const auto now = Clock::now();
        std::chrono::milliseconds wait(200);
        if (dirty_ || save_)
            wait = std::chrono::milliseconds(0);
        else if (lod_)
            wait = std::max(
                std::chrono::milliseconds(0),
                std::chrono::duration_cast<std::chrono::milliseconds>(lastInput_ + kRefine - now));
        // Every waiting event first: the latest parameters win.
        for (std::optional<WebServer::Event> e = server_.next(wait); e;
             e = server_.next(std::chrono::milliseconds(0)))
            if (!handle(session, *e)) return std::nullopt;
        const bool resting = Clock::now() - lastInput_ >= kRefine;
        if (lod_ && resting && !dirty_) dirty_ = true;  // refine what was shown
        if (!(dirty_ || save_) || (server_.clients() == 0 && !save_)) {
            if (everJoined_ && options_.exitWhenIdle && server_.clients() == 0) return std::nullopt;
            continue;
        }
        FrameMessage m = frameMessage(session.host, session.scene, 0);
        m.params.frame = frames_++;
        inFlight_ = InFlight{};
        if (save_) {
            inFlight_.save = save_;
            m.params.preview = save_->command.preview;
            save_.reset();
        } else if (!resting) {
            // Level of detail while the user interacts: fewer pixels and a longer step (opacity
            // stays corrected for it) as the frame time allows, post-classified (a
            // pre-integrated segment costs 5–6 samples: PERFORMANCE.md).
            const Level& level = kLevels[lodLevel_];
            m.params.width = std::max(1, m.params.width / level.divisor);
            m.params.height = std::max(1, m.params.height / level.divisor);
            m.params.sampleDistance *= level.stepFactor;
            m.params.classification = Classification::Post;
            m.params.preview = true;  // and the preview bricks: half the texels per axis
            inFlight_.lod = true;
        }
        if (!inFlight_.save) dirty_ = false;
        return m;
    }
}

std::string ViewerSource::deliver(const Session& session, const FrameMessage& message,
                                  const comp::Frame& frame, const FrameStats& stats) {
    const RenderOptions& o = session.host.options;
    if (inFlight_.save) {
        const Save& s = *inFlight_.save;
        const std::string path = saveFolder(o) + "/" + s.command.file;
        std::string error = writer_.submit(path, frame, writeOptions(o));
        if (error.empty()) error = writer_.finish();
        server_.send(s.client, error.empty()
                                   ? controlReply(s.command.id, {{"path", path},
                                                                 {"frame", message.params.frame},
                                                                 {"state", sessionState(session)}})
                                   : controlError(s.command.id, error));
        return {};
    }
    // A newer message may have changed the parameters while this frame rendered: drop it and
    // render the latest.
    if (dirty_ || server_.pending()) {
        dirty_ = true;
        return {};
    }
    lod_ = inFlight_.lod;
    const auto now = Clock::now();
    // The page sends its next move when this frame arrives: rest counts from here, not from the
    // command (which waited for the frame before it).
    if (lod_) {
        lastInput_ = now;
        // Aim the preview at kLodSeconds a frame: a cheaper level when slower; a finer one when
        // its last frame was within the aim, or this one took under half of it (the view has
        // changed: the volume covers fewer pixels), so that the level does not flip each frame.
        // The first preview compiles the preview bricks' programs: its time says nothing.
        const double t = stats.totalSeconds;
        const int last = static_cast<int>(std::size(kLevels)) - 1;
        if (previews_++ > 0) {
            levelSeconds_[lodLevel_] = t;
            const double finer = lodLevel_ > 0 ? levelSeconds_[lodLevel_ - 1] : 0.0;
            if (t > kLodSeconds && lodLevel_ < last)
                ++lodLevel_;
            else if (lodLevel_ > 0 &&
                     ((finer > 0 && finer <= kLodSeconds) || t < 0.5 * kLodSeconds))
                --lodLevel_;
        }
    }
    shown_.push_back(now);
    while (!shown_.empty() && now - shown_.front() > std::chrono::seconds(1)) shown_.pop_front();
    const Image image = comp::toImage(frame);
    std::vector<unsigned char> bytes;
    try {
        bytes = lod_ ? encodeJpeg(image, o.background, 80) : encodePng(image, o.background);
    } catch (const Error& e) {
        logWarning(e.what());
        return {};
    }
    Json phases = Json::object();
    for (int p = 0; p < kPhaseCount; ++p)
        phases[phaseName(p)] = stats.phases[static_cast<std::size_t>(p)].median;
    const Json header = {{"type", "frame"},
                         {"frame", message.params.frame},
                         {"lod", lod_},
                         {"format", lod_ ? "jpeg" : "png"},
                         {"size", Json::array({frame.width, frame.height})},
                         {"seconds", stats.totalSeconds},
                         {"phases", phases},
                         {"fps", static_cast<double>(shown_.size())}};
    server_.sendFrame(header.dump(), std::move(bytes));
    return {};
}

}  // namespace kdswap::host
