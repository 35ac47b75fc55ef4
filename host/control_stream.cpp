// Control lines over stdin or a Unix socket (see control_stream.h).
#include "host/control_stream.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "host/control_protocol.h"
#include "host/stop_signals.h"
#include "src/log.h"

namespace kdswap::host {

ControlStream::ControlStream(const std::string& spec) {
    if (spec == "stdin") {
        // Replies own stdout; info lines go to stderr.
        setInfoToStderr(true);
    } else if (spec.rfind("unix:", 0) == 0 && spec.size() > 5) {
        socket_ = true;
        path_ = spec.substr(5);
        sockaddr_un address{};
        if (path_.size() >= sizeof address.sun_path)
            throw Error(fmt("--control ", spec, ": socket path longer than ",
                            sizeof address.sun_path - 1, " bytes"));
        struct stat st {};
        if (lstat(path_.c_str(), &st) == 0)
            throw Error(
                fmt("--control ", spec, ": ", path_, " exists; expected a path for a new socket"));
        listenFd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        address.sun_family = AF_UNIX;
        std::memcpy(address.sun_path, path_.c_str(), path_.size());
        if (listenFd_ < 0 ||
            bind(listenFd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
            listen(listenFd_, 4) != 0) {
            const std::string reason = std::strerror(errno);
            if (listenFd_ >= 0) close(listenFd_);
            throw Error(fmt("--control ", spec, ": cannot listen: ", reason));
        }
    } else {
        throw Error(fmt("--control '", spec, "': expected 'stdin' or 'unix:PATH'"));
    }
    if (pipe2(stopPipe_, O_CLOEXEC) != 0) throw Error("--control: cannot create a pipe");
    reader_ = std::thread([this] { readLoop(); });
}

ControlStream::~ControlStream() {
    const char stop = 1;
    if (write(stopPipe_[1], &stop, 1) < 0) {
        // The reader then ends with its input; nothing else to do.
    }
    reader_.join();
    close(stopPipe_[0]);
    close(stopPipe_[1]);
    if (listenFd_ >= 0) {
        close(listenFd_);
        unlink(path_.c_str());
    }
    if (!socket_) setInfoToStderr(false);
}

void ControlStream::push(Line line) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        lines_.push_back(std::move(line));
    }
    ready_.notify_one();
}

bool ControlStream::readLines(int fd, int client) {
    std::string pending;
    std::size_t dropped = 0;  // bytes of a line over the limit, not kept
    char buffer[65536];
    for (;;) {
        pollfd fds[2] = {{fd, POLLIN, 0}, {stopPipe_[0], POLLIN, 0}};
        if (poll(fds, 2, -1) < 0) {
            if (errno == EINTR) continue;
            return true;
        }
        if (fds[1].revents) return false;
        const ssize_t n = read(fd, buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return true;
        for (ssize_t i = 0; i < n; ++i) {
            const char c = buffer[i];
            if (c == '\n') {
                Line line;
                line.client = client;
                line.bytes = pending.size() + dropped;
                if (!dropped) line.text = std::move(pending);
                pending.clear();
                dropped = 0;
                push(std::move(line));
            } else if (dropped || pending.size() >= kMaxTableMessage) {
                // Too long to keep: count it, answer it with an error at its end.
                dropped += pending.size() + 1;
                pending.clear();
            } else {
                pending.push_back(c);
            }
        }
    }
}

void ControlStream::readLoop() {
    if (!socket_) {
        readLines(0, 0);
    } else {
        for (;;) {
            pollfd fds[2] = {{listenFd_, POLLIN, 0}, {stopPipe_[0], POLLIN, 0}};
            if (poll(fds, 2, -1) < 0) {
                if (errno == EINTR) continue;
                break;
            }
            if (fds[1].revents) break;
            const int fd = accept4(listenFd_, nullptr, nullptr, SOCK_CLOEXEC);
            if (fd < 0) continue;
            // A reply waits at most a second for a client that stopped reading.
            timeval timeout{1, 0};
            setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
            int client;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                clientFd_ = fd;
                client = ++client_;
            }
            const bool more = readLines(fd, client);
            {
                std::lock_guard<std::mutex> lock(mutex_);
                clientFd_ = -1;
            }
            close(fd);
            if (!more) break;
        }
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ended_ = true;
    }
    ready_.notify_one();
}

std::optional<ControlStream::Line> ControlStream::next() {
    std::unique_lock<std::mutex> lock(mutex_);
    // A stop signal ends the wait too (checked five times a second).
    while (!ready_.wait_for(lock, std::chrono::milliseconds(200),
                            [&] { return !lines_.empty() || ended_; }))
        if (stopRequested()) return std::nullopt;
    if (lines_.empty()) return std::nullopt;
    Line line = std::move(lines_.front());
    lines_.pop_front();
    return line;
}

void ControlStream::reply(const Line& to, const std::string& text) {
    const std::string out = text + "\n";
    if (!socket_) {
        std::fwrite(out.data(), 1, out.size(), stdout);
        std::fflush(stdout);
        return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (clientFd_ < 0 || to.client != client_) return;  // that client has gone
    std::size_t sent = 0;
    while (sent < out.size()) {
        const ssize_t n = send(clientFd_, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) {
            if (n < 0 && errno == EINTR) continue;
            // Gone, or not reading for a second: stop talking to it.
            shutdown(clientFd_, SHUT_RDWR);
            return;
        }
        sent += static_cast<std::size_t>(n);
    }
}

}  // namespace kdswap::host
