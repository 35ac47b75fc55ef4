// The viewer's HTTP and WebSocket server (see web_server.h), after Beast's asynchronous server
// examples: one io_context on one thread, a session object per connection.
#include "host/web_server.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "host/control_protocol.h"
#include "src/log.h"

namespace kdswap::host {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

bool sameToken(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

std::string randomToken() {
    std::random_device random;  // /dev/urandom on Linux
    static const char* hex = "0123456789abcdef";
    std::string token;
    for (int i = 0; i < 32; ++i) token += hex[random() & 15];
    return token;
}

namespace {

// The value of `key` in the query of `target` ("/ws?token=…"), or "".
std::string queryValue(beast::string_view target, const std::string& key) {
    const std::string t(target);
    const auto q = t.find('?');
    if (q == std::string::npos) return "";
    std::size_t at = q + 1;
    while (at < t.size()) {
        const std::size_t amp = std::min(t.find('&', at), t.size());
        const std::string pair = t.substr(at, amp - at);
        if (pair.rfind(key + "=", 0) == 0) return pair.substr(key.size() + 1);
        at = amp + 1;
    }
    return "";
}

std::string pathOf(beast::string_view target) {
    const std::string t(target);
    return t.substr(0, t.find('?'));
}

class WsSession;

}  // namespace

class WebServer::Impl {
  public:
    explicit Impl(const Options& o) : options(o) {}
    net::io_context ioc{1};
    tcp::acceptor acceptor{ioc};
    Options options;
    std::thread thread;

    mutable std::mutex mutex;
    std::condition_variable ready;
    std::deque<Event> events;
    std::atomic<int> clientCount{0};

    // The io thread's own.
    std::map<int, std::shared_ptr<WsSession>> sessions;
    int nextClient = 1;
    int controller = 0;

    void push(Event e) {
        {
            std::lock_guard<std::mutex> lock(mutex);
            events.push_back(std::move(e));
        }
        ready.notify_one();
    }
    void accept();
    void joined(const std::shared_ptr<WsSession>& s);
    void left(int client);
};

namespace {

// One WebSocket client: reads commands, writes replies and frames from a queue of its own.
class WsSession : public std::enable_shared_from_this<WsSession> {
  public:
    WsSession(tcp::socket socket, WebServer::Impl& impl, int id)
        : ws_(std::move(socket)), impl_(impl), id_(id) {}
    int id() const { return id_; }

    // The request by value: this session owns it while async_accept starts from it.
    // NOLINTNEXTLINE(performance-unnecessary-value-param)
    void start(http::request<http::string_body> request) {
        ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
        // A transfer function may make a message long; beyond that the connection closes.
        ws_.read_message_max(kMaxTableMessage + 1);
        ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
            if (ec) return;
            self->impl_.joined(self);
            self->read();
        });
    }

    // Text replies queue in order; a frame replaces a frame still waiting (not one being
    // written), so a slow reader gets the newest frame and the queue stays short.
    void sendText(std::string text) {
        Outgoing o;
        o.text = std::move(text);
        enqueue(std::move(o));
    }
    void sendFrame(const std::string& header,
                   const std::shared_ptr<const std::vector<unsigned char>>& image) {
        for (std::size_t i = writing_ ? 1 : 0; i < queue_.size();)
            if (queue_[i].image)
                queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
            else
                ++i;
        Outgoing o;
        o.text = header;
        o.image = image;
        enqueue(std::move(o));
    }
    void close() {
        beast::error_code ignored;
        beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    }

  private:
    struct Outgoing {
        std::string text;                                         // a reply, or a frame's header
        std::shared_ptr<const std::vector<unsigned char>> image;  // a frame's image
    };

    void read() {
        ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
            if (ec) {
                self->impl_.left(self->id_);
                return;
            }
            if (!self->ws_.got_text()) {
                self->sendText(controlError(nullptr, "control: expected a text message"));
            } else {
                WebServer::Event e;
                e.kind = WebServer::Event::Kind::Message;
                e.client = self->id_;
                e.text = beast::buffers_to_string(self->buffer_.data());
                e.controls = self->impl_.controller == self->id_;
                self->impl_.push(std::move(e));
            }
            self->buffer_.consume(self->buffer_.size());
            self->read();
        });
    }

    void enqueue(Outgoing o) {
        if (queue_.size() > 1024) {  // a client that reads nothing: let it go
            close();
            return;
        }
        queue_.push_back(std::move(o));
        if (!writing_) write();
    }

    void write() {
        writing_ = true;
        Outgoing& o = queue_.front();
        const bool image = headerSent_;
        ws_.text(!image);
        const net::const_buffer data = image ? net::const_buffer(o.image->data(), o.image->size())
                                             : net::const_buffer(o.text.data(), o.text.size());
        ws_.async_write(data, [self = shared_from_this()](beast::error_code ec, std::size_t) {
            if (ec) {
                self->writing_ = false;
                self->close();
                return;
            }
            Outgoing& sent = self->queue_.front();
            if (sent.image && !self->headerSent_) {
                self->headerSent_ = true;  // the image follows its header
            } else {
                self->headerSent_ = false;
                self->queue_.pop_front();
            }
            if (self->queue_.empty())
                self->writing_ = false;
            else
                self->write();
        });
    }

    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buffer_;
    WebServer::Impl& impl_;
    int id_;
    std::deque<Outgoing> queue_;
    bool writing_ = false;
    bool headerSent_ = false;
};

// One HTTP connection: the page, or the upgrade to a WebSocket; everything needs the token.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
  public:
    HttpSession(tcp::socket socket, WebServer::Impl& impl)
        : stream_(std::move(socket)), impl_(impl) {}
    void start() { read(); }

  private:
    void read() {
        request_ = {};
        stream_.expires_after(std::chrono::seconds(30));
        http::async_read(stream_, buffer_, request_,
                         [self = shared_from_this()](beast::error_code ec, std::size_t) {
                             if (ec) return;
                             self->handle();
                         });
    }

    void respond(http::status status, const std::string& type, std::string body) {
        auto response =
            std::make_shared<http::response<http::string_body>>(status, request_.version());
        response->set(http::field::server, "kdswap");
        response->set(http::field::content_type, type);
        response->set(http::field::cache_control, "no-store");
        response->keep_alive(request_.keep_alive());
        response->body() = std::move(body);
        response->prepare_payload();
        http::async_write(stream_, *response,
                          [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
                              if (!ec && response->keep_alive()) self->read();
                          });
    }

    void handle() {
        const bool token = sameToken(queryValue(request_.target(), "token"), impl_.options.token);
        const std::string path = pathOf(request_.target());
        if (!token) {
            respond(http::status::forbidden, "text/plain",
                    "403 forbidden: open the URL with the token that kdswap serve printed\n");
            return;
        }
        if (websocket::is_upgrade(request_)) {
            // Same origin only: a page elsewhere cannot drive the session with a leaked token.
            const auto origin = request_.find(http::field::origin);
            const auto host = request_.find(http::field::host);
            const bool sameOrigin =
                origin == request_.end() ||
                (host != request_.end() &&
                 std::string(origin->value()) == "http://" + std::string(host->value()));
            if (path != "/ws" || !sameOrigin) {
                respond(http::status::forbidden, "text/plain",
                        "403 forbidden: WebSocket only at /ws, from the page's own origin\n");
                return;
            }
            const int id = impl_.nextClient++;
            std::make_shared<WsSession>(stream_.release_socket(), impl_, id)
                ->start(std::move(request_));
            return;
        }
        if (request_.method() != http::verb::get && request_.method() != http::verb::head) {
            respond(http::status::method_not_allowed, "text/plain",
                    "405: the viewer takes commands on its WebSocket\n");
            return;
        }
        if (path == "/" || path == "/index.html") {
            respond(http::status::ok, "text/html; charset=utf-8", impl_.options.page);
            return;
        }
        respond(http::status::not_found, "text/plain", "404 not found\n");
    }

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    http::request<http::string_body> request_;
    WebServer::Impl& impl_;
};

}  // namespace

void WebServer::Impl::accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
        if (!ec) std::make_shared<HttpSession>(std::move(socket), *this)->start();
        if (acceptor.is_open()) accept();
    });
}

void WebServer::Impl::joined(const std::shared_ptr<WsSession>& s) {
    sessions[s->id()] = s;
    if (controller == 0) controller = s->id();
    ++clientCount;
    Event e;
    e.kind = Event::Kind::Joined;
    e.client = s->id();
    e.controls = controller == s->id();
    push(std::move(e));
}

void WebServer::Impl::left(int client) {
    if (!sessions.erase(client)) return;
    --clientCount;
    if (controller == client) controller = sessions.empty() ? 0 : sessions.begin()->first;
    Event e;
    e.kind = Event::Kind::Left;
    e.client = client;
    push(std::move(e));
    if (controller != 0 && controller != client) {
        // Tell the new controller.
        Event c;
        c.kind = Event::Kind::Joined;
        c.client = controller;
        c.controls = true;
        push(std::move(c));
    }
}

WebServer::WebServer(const Options& options) : impl_(std::make_unique<Impl>(options)) {
    Impl& s = *impl_;
    beast::error_code ec;
    const net::ip::address address = net::ip::make_address(options.bind, ec);
    if (ec)
        throw Error(fmt("--bind ", options.bind, ": expected an IP address (", ec.message(), ")"));
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(options.port));
    s.acceptor.open(endpoint.protocol(), ec);
    if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) s.acceptor.bind(endpoint, ec);
    if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec)
        throw Error(
            fmt("serve: cannot listen on ", options.bind, ":", options.port, ": ", ec.message()));
    s.accept();
    s.thread = std::thread([&s] { s.ioc.run(); });
}

WebServer::~WebServer() {
    Impl& s = *impl_;
    net::post(s.ioc, [&s] {
        beast::error_code ignored;
        s.acceptor.close(ignored);
        for (auto& [id, session] : s.sessions) session->close();
        s.sessions.clear();
    });
    s.ioc.stop();
    s.thread.join();
}

int WebServer::port() const { return impl_->acceptor.local_endpoint().port(); }

std::optional<WebServer::Event> WebServer::next(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(impl_->mutex);
    if (!impl_->ready.wait_for(lock, timeout, [&] { return !impl_->events.empty(); }))
        return std::nullopt;
    Event e = std::move(impl_->events.front());
    impl_->events.pop_front();
    return e;
}

bool WebServer::pending() const {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    return !impl_->events.empty();
}

void WebServer::send(int client, const std::string& text) {
    Impl& s = *impl_;
    net::post(s.ioc, [&s, client, text] {
        const auto it = s.sessions.find(client);
        if (it != s.sessions.end()) it->second->sendText(text);
    });
}

void WebServer::sendFrame(const std::string& header, std::vector<unsigned char> image) {
    Impl& s = *impl_;
    auto shared = std::make_shared<const std::vector<unsigned char>>(std::move(image));
    net::post(s.ioc, [&s, header, shared] {
        for (auto& [id, session] : s.sessions) session->sendFrame(header, shared);
    });
}

int WebServer::clients() const { return impl_->clientCount; }

}  // namespace kdswap::host
