// The transport of the control protocol (host/control_protocol.h): lines in and reply lines
// out, over stdin and stdout, or over a Unix socket whose clients connect one after another. A
// thread of its own reads, so that input never waits on a frame; the frame loop's thread takes
// the lines and writes the replies. A reply to a client that has gone, or that has stopped
// reading for a second, is dropped: it never stalls the frame loop.
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace kdswap::host {

class ControlStream {
  public:
    // `spec`: "stdin", or "unix:PATH" (a socket created at PATH, which must not exist yet, and
    // removed at the end). Throws kdswap::Error naming the spec when it cannot be opened.
    explicit ControlStream(const std::string& spec);
    ~ControlStream();
    ControlStream(const ControlStream&) = delete;
    ControlStream& operator=(const ControlStream&) = delete;

    struct Line {
        std::string text;
        int client = 0;         // which connection sent it (stdin: 0)
        std::size_t bytes = 0;  // its length; above kMaxTableMessage `text` is empty
    };
    // Blocks for the next line; nothing once the input has ended (stdin closed).
    std::optional<Line> next();
    // Writes `text` and a newline to the client that sent `to`.
    void reply(const Line& to, const std::string& text);

  private:
    void readLoop();
    // Reads lines from `fd` until it closes or the stream stops; false when it stopped.
    bool readLines(int fd, int client);
    void push(Line line);

    bool socket_ = false;
    std::string path_;
    int listenFd_ = -1;
    int stopPipe_[2] = {-1, -1};
    std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<Line> lines_;
    bool ended_ = false;
    int clientFd_ = -1;  // the connected client (socket), guarded by mutex_
    int client_ = 0;
    std::thread reader_;
};

}  // namespace kdswap::host
