// The control source: a session driven by the commands of a control stream (`--control stdin`
// or `--control unix:PATH`; docs/control-protocol.md). Commands that change the parameters are
// applied to a copy of the session and checked as a new scene would be (the options, the
// styles, the transfer functions and tables it names); only a copy that passes replaces the
// session, so an invalid command changes nothing. `render` and `save` make a frame with the
// parameters as they stand; every command gets one reply line.
#pragma once

#include <optional>
#include <string>

#include "host/control_protocol.h"
#include "host/control_stream.h"
#include "host/frame_source.h"
#include "host/image_writer.h"

namespace kdswap::host {

class ControlSource : public FrameSource {
  public:
    explicit ControlSource(const std::string& spec);
    std::optional<FrameMessage> next(Session& session) override;
    std::string deliver(const Session& session, const FrameMessage& message,
                        const comp::Frame& frame, const FrameStats& stats) override;
    Load takeLoad() override;
    void loaded(const Session& session, const std::string& error) override;

  private:
    ControlStream stream_;
    ImageWriter writer_;
    // The render or save whose frame is in flight.
    struct Pending {
        ControlStream::Line line;
        ControlCommand command;
    };
    std::optional<Pending> pending_;
    std::optional<Load> load_;  // load_scene: the scene, until the loop takes it
    int frames_ = 0;
};

// Applies a command that changes the parameters (set, volume, camera, time) to `session`,
// reports it (get) or writes it as a scene file (save_scene); returns the reply's fields. Throws
// kdswap::Error with one line, leaving the session as it was.
nlohmann::json applyControl(Session& session, const ControlCommand& command);

// The session's state as the `get` reply and the viewer's page show it: the camera, the fusion
// mode, image size, method, classification, sample distance and the scene's world box, and per
// volume its path, label flag, visibility, time step and steps, data range and histogram, style
// and transfer function (a ParaView preset object).
nlohmann::json sessionState(const Session& session);

// The folder saves go to: --out's.
std::string saveFolder(const RenderOptions& options);

// What load_scene asks for: the session's own options (sessionOptions) with the scene's — a
// file in the output folder, or the inline object, whose relative paths resolve against that
// folder — checked as `kdswap render --scene` checks them (headers, tables). Throws
// kdswap::Error with one line; the session is left as it was.
FrameSource::Load prepareLoad(const Session& session, const ControlCommand& command);

}  // namespace kdswap::host
