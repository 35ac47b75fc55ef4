// The viewer source (`kdswap serve`): the session driven from a browser page
// (host/web/viewer.html) over the web server (host/web_server.h), with the commands of the
// control protocol. Between frames it takes every waiting message first, so the latest
// parameters win; while the user interacts it renders previews (host/level_of_detail.h) and
// sends JPEG, and once input has stopped it renders the full frame and sends PNG. A frame whose
// parameters a newer message has changed while it rendered is dropped, never shown.
#pragma once

#include <chrono>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "host/control_protocol.h"
#include "host/frame_source.h"
#include "host/image_writer.h"
#include "host/level_of_detail.h"
#include "host/web_server.h"
#include "src/clock.h"

namespace kdswap::host {

struct ServeOptions {
    std::string bind = "127.0.0.1";
    int port = 8080;
    bool exitWhenIdle = false;  // end once the last client leaves
};

class ViewerSource : public FrameSource {
  public:
    // Starts the server and prints `http://HOST:PORT/?token=TOKEN` on a line of its own.
    ViewerSource(const ServeOptions& options, const std::string& pagePath);
    std::optional<FrameMessage> next(Session& session) override;
    std::string deliver(const Session& session, const FrameMessage& message,
                        const comp::Frame& frame, const FrameStats& stats) override;
    Load takeLoad() override;
    void loaded(const Session& session, const std::string& error) override;

  private:
    // Applies one event; false when the session should end.
    bool handle(Session& session, const WebServer::Event& event);

    ServeOptions options_;
    std::string token_;
    WebServer server_;
    bool dirty_ = true;  // the parameters changed since the last frame
    LevelOfDetail lod_;
    bool everJoined_ = false;
    struct Save {
        int client = 0;
        ControlCommand command;
    };
    std::optional<Save> save_;  // asked for: a full frame, written to a file
    struct Loading {
        int client = 0;
        nlohmann::json id;
        std::optional<Load> load;  // until the loop takes it
    };
    std::optional<Loading> loading_;  // load_scene: the scene, and whom to answer
    struct InFlight {
        bool lod = false;
        std::optional<Save> save;
    } inFlight_;
    int frames_ = 0;
    std::deque<Clock::time_point> shown_;  // the last second's frames, for the frame rate
    ImageWriter writer_;
};

}  // namespace kdswap::host
