// The viewer's server (`kdswap serve`): HTTP for the page and a WebSocket for the control
// protocol's commands and the frames, from Boost.Beast (Debian's Boost: header-only, the
// reference HTTP/WebSocket implementation on Asio). It runs on a thread of its own and never
// calls MPI; the frame loop's thread takes its events and hands it replies and frames, which
// it sends without waiting: a client that reads slowly keeps only the newest frame queued.
//
// Security: bound to 127.0.0.1 unless told otherwise; every request needs the session's random
// token (`?token=` on the page and the WebSocket), compared in constant time — without it the
// answer is 403; a WebSocket upgrade whose Origin is not the page's own is refused. The first
// client to connect controls the session; the others watch (their commands other than `get`
// are refused) until the controller leaves.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kdswap::host {

class WebServer {
  public:
    struct Options {
        std::string bind = "127.0.0.1";
        int port = 8080;  // 0: any free port (port() tells which)
        std::string token;
        std::string page;  // the page's HTML
    };
    // Binds and listens, then serves on its own thread. Throws kdswap::Error naming the
    // address when it cannot bind.
    explicit WebServer(const Options& options);
    ~WebServer();  // closes every connection and joins the thread
    WebServer(const WebServer&) = delete;
    WebServer& operator=(const WebServer&) = delete;

    int port() const;

    struct Event {
        enum class Kind { Message, Joined, Left } kind = Kind::Message;
        int client = 0;
        std::string text;       // Message: one control command
        bool controls = false;  // whether `client` controls the session
    };
    // The next event, waiting at most `timeout`; nothing when none came.
    std::optional<Event> next(std::chrono::milliseconds timeout);
    // Whether an event is waiting (a frame being delivered is then already stale).
    bool pending() const;
    // Thread-safe, never blocking: a text message to one client; a frame (a JSON header, then
    // the encoded image as a binary message) to every client.
    void send(int client, const std::string& text);
    void sendFrame(const std::string& header, std::vector<unsigned char> image);
    int clients() const;

    class Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

// True when `a` equals `b`; the time taken depends only on their lengths.
bool sameToken(const std::string& a, const std::string& b);
// 32 hex digits from the system's random source.
std::string randomToken();

}  // namespace kdswap::host
