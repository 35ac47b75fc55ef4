// The control protocol end to end (docs/control-protocol.md): a session driven by commands on
// stdin renders what a batch render of the same parameters renders — the same code makes both
// frames, so they must be equal, not close (bound: 1e-6, float rounding of nothing); invalid
// messages of every kind get an error reply naming the cause and change nothing; and over a Unix
// socket, clients come and go, and one that stops reading does not stall the session.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "src/image.h"
#include "src/log.h"
#include "tests/host/run_kdswap.h"

namespace kdswap::test {
namespace {

using Json = nlohmann::json;

const char* kVolume = "--volume marschner-lobb:40 --size 96x96 --quiet";
// Bricks of 64³ where the brick resolution is not what a test is about: the protocol's answers
// and a session's frames against batch renders hold at any, and 256³ texels resampled from 40³
// voxels on every rank of every run are most of these tests' time under the sanitizers.
const char* kBricks = " --brick-res 64";

// The reply lines (those that parse as JSON objects) of a run's output, in order.
std::vector<Json> replies(const std::string& output) {
    std::vector<Json> out;
    std::istringstream lines(output);
    std::string line;
    while (std::getline(lines, line)) {
        if (line.empty() || line[0] != '{') continue;
        const Json j = Json::parse(line, nullptr, false);
        if (j.is_object()) out.push_back(j);
    }
    return out;
}

RunResult runControl(const std::string& dir, const std::vector<std::string>& commands,
                     const std::string& flags) {
    std::ofstream in(dir + "/commands.jsonl", std::ios::binary);
    for (std::string c : commands) {
        // One line each (the raw strings here wrap for reading).
        for (char& ch : c)
            if (ch == '\n') ch = ' ';
        in << c << "\n";
    }
    in.close();
    return runKdswap(3,
                     fmt("render ", kVolume, " ", flags, " --control stdin --out ", dir,
                         "/unused.png < ", dir, "/commands.jsonl"),
                     120);
}

void expectEqual(const std::string& a, const std::string& b) {
    ASSERT_TRUE(fileExists(a)) << a;
    ASSERT_TRUE(fileExists(b)) << b;
    const double e = maxAbsDifference(readImage(a), readImage(b));
    std::printf("%s against %s: max difference %g\n", a.c_str(), b.c_str(), e);
    EXPECT_LE(e, 1e-6) << a << " vs " << b;
}

TEST(ControlStdin, SavedFramesEqualBatchRenders) {
    const std::string dir = freshDir("control_stdin");
    // The batch: frame 1 of a 60° orbit over 2 frames is 30° round; Phong; the mri-like table.
    writeText(
        dir + "/tf.json",
        R"([{"RGBPoints": [0, 0.2, 0.3, 1, 1, 1, 0.9, 0.4], "Points": [0, 0, 0.5, 0, 1, 0.8, 0.5, 0]}])");
    const RunResult batch =
        runKdswap(3, fmt("render ", kVolume, kBricks, " --shading phong --tf ", dir,
                         "/tf.json --frames 2 --orbit 60 --out ", dir, "/batch.exr"));
    ASSERT_EQ(batch.status, 0) << batch.output;
    const RunResult r = runControl(
        dir,
        {R"({"id": 1, "cmd": "volume", "volume": 1, "set": {"style": {"shading": "phong"},
              "transfer_function": [{"RGBPoints": [0, 0.2, 0.3, 1, 1, 1, 0.9, 0.4],
                                     "Points": [0, 0, 0.5, 0, 1, 0.8, 0.5, 0]}]}})",
         R"({"id": 2, "cmd": "save", "file": "c0.exr"})",
         R"({"id": 3, "cmd": "camera", "azimuth": 30})", R"({"id": 4, "cmd": "render"})",
         R"({"id": 5, "cmd": "save", "file": "c1.exr"})",
         R"({"id": 6, "cmd": "save_scene", "file": "session.json"})",
         R"({"id": "last", "cmd": "quit"})"},
        kBricks);
    ASSERT_EQ(r.status, 0) << r.output;
    for (int code : r.rankCodes) EXPECT_EQ(code, 0) << r.output;
    const std::vector<Json> got = replies(r.output);
    ASSERT_EQ(got.size(), 7u) << r.output;
    for (const Json& j : got) EXPECT_TRUE(j["ok"].get<bool>()) << j.dump();
    EXPECT_EQ(got[0]["id"], 1);
    EXPECT_EQ(got[6]["id"], "last");
    EXPECT_EQ(got[5]["path"], dir + "/session.json");
    EXPECT_EQ(got[4]["path"], dir + "/c1.exr");
    EXPECT_EQ(got[3]["frame"], 1);
    expectEqual(dir + "/c0.exr", dir + "/batch_0000.exr");
    expectEqual(dir + "/c1.exr", dir + "/batch_0001.exr");
    // The session saved as a scene starts again where it was: the same frame.
    const RunResult again = runKdswap(
        3, fmt("render --scene ", dir, "/session.json --quiet --out ", dir, "/from_scene.exr"));
    ASSERT_EQ(again.status, 0) << again.output;
    expectEqual(dir + "/from_scene.exr", dir + "/c1.exr");
}

// `render` and `save` with "preview" draw from the preview bricks, which the ranks of an
// interactive session resample from the same voxels at half the texels per axis: the frame
// equals a batch render at half the brick resolution, and the full frames of that session still
// equal a batch render at the full one (the preview's coarser texels need wider ghosts, which
// must not change the full bricks). Brick res 32 over 2 render ranks downsamples the 40³ field
// (20 × 40 × 40 voxels a brick), where the preview's Gaussian reaches furthest.
TEST(ControlStdin, PreviewFramesEqualBatchRendersAtHalfTheBrickRes) {
    const std::string dir = freshDir("control_preview");
    // A table over [0, 1] in data units: the default ramp spans the bricks' value range, which
    // the coarser texels narrow.
    writeText(dir + "/tf.json", R"([{"RGBPoints": [0, 0.2, 0.3, 1, 1, 1, 0.9, 0.4],
                                     "Points": [0, 0, 0.5, 0, 1, 0.8, 0.5, 0]}])");
    const std::string style = fmt("--shading phong --tf ", dir, "/tf.json");
    for (const char* res : {"32", "16"}) {
        const RunResult batch = runKdswap(3, fmt("render ", kVolume, " ", style, " --brick-res ",
                                                 res, " --out ", dir, "/batch", res, ".exr"));
        ASSERT_EQ(batch.status, 0) << batch.output;
    }
    const RunResult r = runControl(dir,
                                   {R"({"id": 1, "cmd": "save", "file": "full.exr"})",
                                    R"({"id": 2, "cmd": "save", "file": "preview.exr",
                                        "preview": true})",
                                    R"({"id": 3, "cmd": "render", "preview": true})",
                                    R"({"id": 4, "cmd": "save", "file": "again.exr"})"},
                                   style + " --brick-res 32");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::vector<Json> got = replies(r.output);
    ASSERT_EQ(got.size(), 4u) << r.output;
    for (const Json& j : got) EXPECT_TRUE(j["ok"].get<bool>()) << j.dump();
    expectEqual(dir + "/full.exr", dir + "/batch32.exr");
    expectEqual(dir + "/preview.exr", dir + "/batch16.exr");
    expectEqual(dir + "/again.exr", dir + "/batch32.exr");
    // The two resolutions differ, so the equalities above tell the bricks apart.
    const double apart =
        maxAbsDifference(readImage(dir + "/batch32.exr"), readImage(dir + "/batch16.exr"));
    std::printf("brick res 32 against 16: max difference %g\n", apart);
    EXPECT_GT(apart, 1e-2);
    // Without preview bricks, "preview" draws the full ones.
    const RunResult off =
        runControl(dir, {R"({"id": 1, "cmd": "save", "file": "off.exr", "preview": true})"},
                   style + " --brick-res 32 --no-preview-bricks");
    ASSERT_EQ(off.status, 0) << off.output;
    expectEqual(dir + "/off.exr", dir + "/batch32.exr");
}

// load_scene replaces the session by a scene — a file in the output folder or an inline object —
// and the render ranks load its volumes: each frame after it equals a batch render of that
// scene. A scene that fails on the host (a missing file, a volume that does not open) changes
// nothing; one that fails on the render ranks (bricks over --max-memory, which the session
// keeps) is undone: the ranks
// load the session's own volumes again, and the next frame is the one before the load.
TEST(ControlStdin, LoadSceneReplacesTheVolumes) {
    const std::string dir = freshDir("control_load");
    const RunResult ml =
        runKdswap(3, fmt("render ", kVolume, " --brick-res 32 --out ", dir, "/ml.exr"));
    ASSERT_EQ(ml.status, 0) << ml.output;
    const RunResult sphere =
        runKdswap(3, "render --volume sphere:32 --brick-res 32 --size 64x80 --quiet --out " + dir +
                         "/sphere.exr");
    ASSERT_EQ(sphere.status, 0) << sphere.output;
    writeText(dir + "/sphere.json",
              R"({"volume": {"path": "sphere:32", "brick_res": 32}, "image": {"size": [64, 80]},
                  "output": {"path": "/elsewhere/x.png"}})");
    const RunResult r = runControl(
        dir,
        {R"({"id": 1, "cmd": "save", "file": "s0.exr"})",
         R"({"id": 2, "cmd": "load_scene", "file": "sphere.json"})",
         R"({"id": 3, "cmd": "save", "file": "s1.exr"})",
         R"({"id": 4, "cmd": "load_scene", "file": "missing.json"})",
         R"({"id": 5, "cmd": "load_scene", "scene": {"volume": {"path": "/nonexistent/v.nii"}}})",
         R"({"id": 6, "cmd": "load_scene", "scene": {"volume": {"path": "marschner-lobb:40"}}})",
         R"({"id": 7, "cmd": "save", "file": "s2.exr"})",
         R"({"id": 8, "cmd": "load_scene", "file": "../escape.json"})",
         R"({"id": 9, "cmd": "load_scene", "scene": {"volume": {"path": "marschner-lobb:40",
                                                                 "brick_res": 32},
                                                      "image": {"size": [96, 96]}}})",
         R"({"id": 10, "cmd": "save", "file": "s3.exr"})"},
        "--brick-res 32 --max-memory 40M");
    ASSERT_EQ(r.status, 0) << r.output;
    for (int code : r.rankCodes) EXPECT_EQ(code, 0) << r.output;
    const std::vector<Json> got = replies(r.output);
    ASSERT_EQ(got.size(), 10u) << r.output;
    const auto ok = [&](int i) { return got[static_cast<std::size_t>(i)]["ok"].get<bool>(); };
    const auto error = [&](int i) {
        return got[static_cast<std::size_t>(i)].value("error", std::string());
    };
    for (int i : {0, 1, 2, 6, 8, 9}) EXPECT_TRUE(ok(i)) << got[static_cast<std::size_t>(i)].dump();
    EXPECT_EQ(got[1]["volumes"][0]["path"], "sphere:32");
    EXPECT_EQ(got[1]["size"], Json::array({64, 80}));
    EXPECT_FALSE(ok(3));
    EXPECT_NE(error(3).find("missing.json"), std::string::npos) << error(3);
    EXPECT_FALSE(ok(4));
    EXPECT_NE(error(4).find("/nonexistent/v.nii"), std::string::npos) << error(4);
    EXPECT_FALSE(ok(5));  // at the default 256³ a brick, the render ranks exceed --max-memory
    EXPECT_NE(error(5).find("max-memory"), std::string::npos) << error(5);
    EXPECT_FALSE(ok(7));
    EXPECT_NE(error(7).find("plain file name"), std::string::npos) << error(7);
    expectEqual(dir + "/s0.exr", dir + "/ml.exr");
    expectEqual(dir + "/s1.exr", dir + "/sphere.exr");
    expectEqual(dir + "/s2.exr", dir + "/sphere.exr");  // the failed load was undone
    expectEqual(dir + "/s3.exr", dir + "/ml.exr");
    // Saves stayed in the session's output folder, not the scene's.
    EXPECT_TRUE(fileExists(dir + "/s1.exr"));
}

// Each bad message gets {"ok": false} with a cause and its id where it had one; the frame saved
// after them equals a batch render of the starting parameters.
TEST(ControlStdin, BadMessagesGetErrorsAndChangeNothing) {
    const std::string dir = freshDir("control_bad");
    const RunResult batch =
        runKdswap(3, fmt("render ", kVolume, kBricks, " --out ", dir, "/batch.exr"));
    ASSERT_EQ(batch.status, 0) << batch.output;
    struct Bad {
        std::string message, needle;
    };
    const std::vector<Bad> bad = {
        {"not json", "malformed JSON"},
        {"[1, 2]", "expected a JSON object"},
        {R"({"id": 7})", "missing field 'cmd'"},
        {R"({"id": 8, "cmd": "explode"})", "cmd 'explode': expected render"},
        {R"({"id": 9, "cmd": "camera", "azimuth": "left"})", "camera.azimuth"},
        {R"({"id": 10, "cmd": "camera", "zoom": 0})", "camera.zoom 0: expected a number in"},
        {R"({"id": 11, "cmd": "camera", "spin": 3})", "spin"},
        {R"({"id": 12, "cmd": "volume", "volume": 3, "set": {"visible": false}})",
         "volume 3: the session has 1 volume"},
        {R"({"id": 13, "cmd": "volume", "volume": 1, "set": {"path": "/etc/passwd"}})",
         "volume.set.path: fixed when the session starts"},
        {R"({"id": 14, "cmd": "set", "scene": {"render": {"method": "teleport"}}})", "teleport"},
        {R"({"id": 15, "cmd": "set", "scene": {"image": {"size": [0, 10]}}})", "size"},
        {R"({"id": 16, "cmd": "save", "file": "../../escape.png"})", "plain file name"},
        {R"({"id": 17, "cmd": "save", "file": "x.txt"})", "ending in .png or .exr"},
        {R"({"id": 18, "cmd": "time", "step": 5})", "no volume is a time series"},
        {R"({"id": 19, "cmd": "volume", "volume": 1, "set": {"style": {"shading": "gooch"},
             "transfer_function": "/nonexistent/tf.json"}})",
         "nonexistent"},
        {R"({"id": 20, "cmd": "set", "scene": {"camera": {"position": [0, 0, 0], "focal_point": [0, 0, 0]}}})",
         "camera"},
        {fmt(R"({"id": 21, "cmd": "get", "pad": ")", std::string(70000, 'x'), "\"}"),
         "at most 65536"},
        {R"({"id": 22, "cmd": "render", "preview": "yes"})", "render.preview"},
        {R"({"id": 23, "cmd": "get", "preview": true})", "preview"},
        {R"({"id": 24, "cmd": "load_scene"})", "expected 'file' or 'scene'"},
        {R"({"id": 25, "cmd": "load_scene", "scene": 5})", "expected a scene object"},
        {R"({"id": 26, "cmd": "load_scene", "scene": {"render": {"method": "teleport"}}})",
         "teleport"},
    };
    std::vector<std::string> commands;
    for (const Bad& b : bad) commands.push_back(b.message);
    commands.emplace_back(R"({"id": "after", "cmd": "save", "file": "after.exr"})");
    const RunResult r = runControl(dir, commands, kBricks);
    ASSERT_EQ(r.status, 0) << r.output;  // input ended: the session ends cleanly
    EXPECT_EQ(r.output.find("error:"), std::string::npos) << r.output;
    const std::vector<Json> got = replies(r.output);
    ASSERT_EQ(got.size(), bad.size() + 1) << r.output;
    for (std::size_t i = 0; i < bad.size(); ++i) {
        EXPECT_FALSE(got[i]["ok"].get<bool>()) << bad[i].message.substr(0, 200);
        const std::string error = got[i].value("error", "");
        EXPECT_NE(error.find(bad[i].needle), std::string::npos) << "message " << i << ": " << error;
        if (i >= 2) {
            EXPECT_EQ(got[i]["id"], static_cast<int>(i + 5)) << error;
        }
    }
    EXPECT_TRUE(got.back()["ok"].get<bool>()) << got.back().dump();
    expectEqual(dir + "/after.exr", dir + "/batch.exr");
}

// A client of the Unix socket: connects (waiting for the socket to appear), sends, reads lines.
class Client {
  public:
    explicit Client(const std::string& path) {
        for (int tries = 0; tries < 600 && fd_ < 0; ++tries) {
            const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
            sockaddr_un a{};
            a.sun_family = AF_UNIX;
            std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
            if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
                fd_ = fd;
            } else {
                close(fd);
                std::this_thread::sleep_for(std::chrono::milliseconds(100));
            }
        }
    }
    ~Client() {
        if (fd_ >= 0) close(fd_);
    }
    bool connected() const { return fd_ >= 0; }
    // False once the session has dropped this client.
    bool send(const std::string& line) {
        const std::string out = line + "\n";
        return ::send(fd_, out.data(), out.size(), MSG_NOSIGNAL) ==
               static_cast<ssize_t>(out.size());
    }
    // The next reply line, or "" after 60 s or at the end of the connection.
    std::string readLine() {
        for (;;) {
            const auto nl = buffer_.find('\n');
            if (nl != std::string::npos) {
                std::string line = buffer_.substr(0, nl);
                buffer_.erase(0, nl + 1);
                return line;
            }
            pollfd p{fd_, POLLIN, 0};
            if (poll(&p, 1, 60000) <= 0) return "";
            char chunk[4096];
            const ssize_t n = read(fd_, chunk, sizeof chunk);
            if (n <= 0) {
                closedByPeer_ = true;  // end of file, or reset by the session
                return "";
            }
            buffer_.append(chunk, static_cast<std::size_t>(n));
        }
    }
    // Whether a read met the end of the connection (not a timeout).
    bool closedByPeer() const { return closedByPeer_; }

  private:
    int fd_ = -1;
    std::string buffer_;
    bool closedByPeer_ = false;
};

TEST(ControlSocket, ClientsComeAndGoAndASlowOneDoesNotStall) {
    const std::string dir = freshDir("control_socket");
    const std::string path = dir + "/kdswap.sock";
    RunResult r;
    std::thread session([&] {
        r = runKdswap(3,
                      fmt("render ", kVolume, kBricks, " --control unix:", path, " --out ", dir,
                          "/unused.png"),
                      120);
    });
    {
        // One client asks and leaves without a word.
        Client a(path);
        ASSERT_TRUE(a.connected());
        ASSERT_TRUE(a.send(R"({"id": 1, "cmd": "render"})"));
        const Json reply = Json::parse(a.readLine());
        EXPECT_TRUE(reply["ok"].get<bool>()) << reply.dump();
    }
    {
        // One sends thousands of commands and never reads a reply: once its replies fill the
        // socket, the session drops it within a second a reply.
        Client slow(path);
        ASSERT_TRUE(slow.connected());
        int sent = 0;
        while (sent < 4000 && slow.send(R"({"cmd": "get"})")) ++sent;
        std::printf("the slow client sent %d commands before it was dropped\n", sent);
        // The next client is served once the slow one is dropped.
        Client c(path);
        ASSERT_TRUE(c.connected());
        ASSERT_TRUE(c.send(R"({"id": "save", "cmd": "save", "file": "socket.png"})"));
        const std::string saved = c.readLine();
        ASSERT_FALSE(saved.empty()) << "no reply to the client after the slow one";
        EXPECT_TRUE(Json::parse(saved)["ok"].get<bool>()) << saved;
        // The slow client was dropped, not merely outlasted: what the session sent it before
        // ends in end-of-file (its replies were far fewer than the commands it sent).
        int replies = 0;
        while (!slow.readLine().empty()) ++replies;
        std::printf("the slow client had %d replies waiting when it was dropped\n", replies);
        EXPECT_TRUE(slow.closedByPeer()) << "the session never dropped the slow client";
        EXPECT_LT(replies, sent);
        ASSERT_TRUE(c.send(R"({"id": "bye", "cmd": "quit"})"));
        EXPECT_EQ(Json::parse(c.readLine())["id"], "bye");
    }
    session.join();
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(fileExists(dir + "/socket.png"));
    EXPECT_FALSE(fileExists(path)) << "the socket is removed at the end";
}

}  // namespace
}  // namespace kdswap::test
