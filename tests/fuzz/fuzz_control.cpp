// Control messages (host/control_protocol.h): every line parsed and checked as a session does
// before applying it; the scene and volume objects a message carries go through the scene
// parser into a copy of default options, as a session's copy does.
#include "host/control_protocol.h"
#include "host/options.h"
#include "host/scene_file.h"
#include "src/log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view line(reinterpret_cast<const char*>(data), size);
    nlohmann::json id;
    try {
        const kdswap::host::ControlCommand c = kdswap::host::parseControlCommand(line, &id);
        kdswap::host::RenderOptions options;
        if (c.kind == kdswap::host::ControlKind::Set)
            kdswap::host::applySceneJson(c.body, "control", ".", options);
        if (c.kind == kdswap::host::ControlKind::Volume)
            kdswap::host::applySceneVolumeJson(c.body, "control", ".", options.first());
        (void)kdswap::host::controlReply(id, nlohmann::json::object());
    } catch (const kdswap::Error& e) {
        (void)kdswap::host::controlError(id, e.what());
    }
    return 0;
}
