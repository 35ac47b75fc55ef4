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
                lod_.rest();  // full quality at once
                break;
            case ControlKind::Save:
                save_ = Save{e.client, c};
                break;
            case ControlKind::LoadScene:
                // Checked here (headers, tables) before the render ranks drop anything.
                loading_ = Loading{e.client, id, prepareLoad(session, c)};
                break;
            default: {
                const Json reply = applyControl(session, c);
                server_.send(e.client, controlReply(id, reply));
                if (c.kind != ControlKind::Get && c.kind != ControlKind::SaveScene) {
                    dirty_ = true;
                    lod_.input();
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
        const std::chrono::milliseconds wait =
            dirty_ || save_ ? std::chrono::milliseconds(0)
                            : lod_.untilRefine().value_or(std::chrono::milliseconds(200));
        // Every waiting event first: the latest parameters win.
        for (std::optional<WebServer::Event> e = server_.next(wait); e;
             e = server_.next(std::chrono::milliseconds(0)))
            if (!handle(session, *e)) return std::nullopt;
        if (loading_ && loading_->load) {
            FrameMessage m;
            m.params.command = FrameCommand::Load;
            return m;
        }
        if (lod_.refineDue()) dirty_ = true;  // refine what was shown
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
        } else if (!lod_.resting()) {
            lod_.toPreview(m);
            inFlight_.lod = true;
        }
        if (!inFlight_.save) dirty_ = false;
        return m;
    }
}

FrameSource::Load ViewerSource::takeLoad() {
    KDSWAP_CHECK(loading_ && loading_->load);
    Load load = std::move(*loading_->load);
    loading_->load.reset();
    return load;
}

void ViewerSource::loaded(const Session& session, const std::string& error) {
    KDSWAP_CHECK(loading_.has_value());
    // The page that asked rebuilds its panel from the new state; every page gets its frame.
    server_.send(loading_->client,
                 error.empty() ? controlReply(loading_->id,
                                              {{"loaded", true}, {"state", sessionState(session)}})
                               : controlError(loading_->id, error));
    loading_.reset();
    dirty_ = true;
    lod_.rest();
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
    const bool preview = inFlight_.lod;
    lod_.shown(preview, stats.totalSeconds);
    const auto now = Clock::now();
    shown_.push_back(now);
    while (!shown_.empty() && now - shown_.front() > std::chrono::seconds(1)) shown_.pop_front();
    const Image image = comp::toImage(frame);
    std::vector<unsigned char> bytes;
    try {
        bytes = preview ? encodeJpeg(image, o.background, 80) : encodePng(image, o.background);
    } catch (const Error& e) {
        logWarning(e.what());
        return {};
    }
    Json phases = Json::object();
    for (int p = 0; p < kPhaseCount; ++p)
        phases[phaseName(p)] = stats.phases[static_cast<std::size_t>(p)].median;
    const Json header = {{"type", "frame"},
                         {"frame", message.params.frame},
                         {"lod", preview},
                         {"format", preview ? "jpeg" : "png"},
                         {"size", Json::array({frame.width, frame.height})},
                         {"seconds", stats.totalSeconds},
                         {"phases", phases},
                         {"fps", static_cast<double>(shown_.size())}};
    server_.sendFrame(header.dump(), std::move(bytes));
    return {};
}

}  // namespace kdswap::host
