// The control protocol's parser (host/control_protocol.h) on its own: what each command
// carries, and the limits — size, types, ranges, fixed fields — each refused with its field.
#include "host/control_protocol.h"

#include <gtest/gtest.h>

#include "src/log.h"

namespace kdswap::host {
namespace {

std::string errorOf(const std::string& line) {
    nlohmann::json id;
    try {
        parseControlCommand(line, &id);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(UnitControlProtocol, CommandsCarryTheirFields) {
    nlohmann::json id;
    ControlCommand c = parseControlCommand(
        R"({"id": "x", "cmd": "camera", "azimuth": 10, "elevation": -5, "zoom": 2,
            "pan": [0.5, -1], "view_angle": 40})",
        &id);
    EXPECT_EQ(id, "x");
    EXPECT_EQ(c.kind, ControlKind::Camera);
    EXPECT_EQ(c.azimuth, 10);
    EXPECT_EQ(c.elevation, -5);
    EXPECT_EQ(c.zoom, 2);
    EXPECT_EQ(c.panX, 0.5);
    EXPECT_EQ(c.panY, -1);
    EXPECT_EQ(c.body["view_angle"], 40);
    c = parseControlCommand(R"({"cmd": "volume", "volume": 2, "set": {"visible": false}})", &id);
    EXPECT_EQ(c.kind, ControlKind::Volume);
    EXPECT_EQ(c.volume, 1);
    EXPECT_TRUE(id.is_null());
    c = parseControlCommand(R"({"cmd": "save", "file": "a_b-1.png"})", &id);
    EXPECT_EQ(c.file, "a_b-1.png");
    c = parseControlCommand(R"({"cmd": "save_scene", "file": "s.json"})", &id);
    EXPECT_EQ(c.kind, ControlKind::SaveScene);
    EXPECT_EQ(c.file, "s.json");
    c = parseControlCommand(R"({"cmd": "time", "step": 4})", &id);
    EXPECT_EQ(c.step, 4);
    EXPECT_EQ(c.volume, -1);
}

TEST(UnitControlProtocol, LimitsAreRefusedWithTheirField) {
    EXPECT_NE(errorOf(R"({"cmd": "camera", "azimuth": 1e9})").find("camera.azimuth"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "camera", "pan": [1, 2, 3]})").find("camera.pan"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "volume", "volume": 5, "set": {}})").find("volume.volume 5"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "volume", "volume": 1.5, "set": {}})").find("integer"),
              std::string::npos);
    EXPECT_NE(
        errorOf(R"({"cmd": "set", "scene": {"volumes": []}})").find("set.scene.volumes: fixed"),
        std::string::npos);
    EXPECT_NE(
        errorOf(R"({"cmd": "set", "scene": {"render": {"brick_res": 64}}})").find("brick_res"),
        std::string::npos);
    // What a session may change comes from the parameter tables' rows: the animation and the
    // output are fixed, as is a volume's temporal enhancement; the image and the style are not.
    EXPECT_NE(errorOf(R"({"cmd": "set", "scene": {"animation": {"frames": 2}}})")
                  .find("set.scene.animation: fixed"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "set", "scene": {"output": {"depth": true}}})")
                  .find("set.scene.output: fixed"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "volume", "volume": 1, "set": {"temporal": {"band": [0, 1]}}})")
                  .find("volume.set.temporal: fixed"),
              std::string::npos);
    EXPECT_EQ(
        errorOf(R"({"cmd": "set", "scene": {"image": {"size": [64, 64]}, "fusion": "weight"}})"),
        "");
    EXPECT_EQ(errorOf(R"({"cmd": "volume", "volume": 1, "set": {"style": {"density": 2}}})"), "");
    EXPECT_NE(errorOf(R"({"cmd": "save", "file": ".hidden.png"})").find("plain file name"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "save", "file": "a/b.png"})").find("plain file name"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "time", "step": -1})").find("time.step -1"), std::string::npos);
    EXPECT_NE(errorOf(R"({"cmd": "save_scene", "file": "s.png"})").find("ending in .json"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"id": [1], "cmd": "get"})").find("control: id"), std::string::npos);
    EXPECT_NE(errorOf("{\"cmd\": \"get\"} trailing").find("malformed JSON"), std::string::npos);
    // 64 KiB, unless a transfer function makes it long (then 4 MiB).
    const std::string pad(70000, ' ');
    EXPECT_NE(errorOf("{\"cmd\": \"render\"" + pad + "}").find("at most 65536"), std::string::npos);
    EXPECT_EQ(errorOf(R"({"cmd": "volume", "volume": 1, "set": {"transfer_function": "mri"})" +
                      pad + "}"),
              "");
    EXPECT_NE(errorOf("{\"cmd\": \"get\", \"x\": \"" + std::string(5 << 20, 'x') + "\"}")
                  .find("at most 4194304"),
              std::string::npos);
}

TEST(UnitControlProtocol, RepliesEchoTheId) {
    EXPECT_EQ(controlReply(7, {{"frame", 2}}), R"({"frame":2,"id":7,"ok":true})");
    EXPECT_EQ(controlError("a", "control: bad"), R"({"error":"control: bad","id":"a","ok":false})");
}

}  // namespace
}  // namespace kdswap::host
