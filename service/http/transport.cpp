#include "http/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace rockdem::http {

namespace {

using Clock = std::chrono::steady_clock;

struct Connection {
    int fd = -1;
    std::string buffer;          ///< bytes read and not yet part of a served request
    Clock::time_point deadline;  ///< head must be complete (or, idle, the next one begin) by then
    bool idle = false;           ///< between requests of a keep-alive connection
    std::size_t served = 0;
    ~Connection() {
        if (fd >= 0) ::close(fd);
    }
};

const char* reason_of(int status) {
    switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 408: return "Request Timeout";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 431: return "Request Header Fields Too Large";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    case 505: return "HTTP Version Not Supported";
    default: return "Error";
    }
}

/// Writes all of `data` within `timeout` per stall; false when the peer is gone or too slow.
bool write_all(int fd, const char* data, std::size_t size, std::chrono::milliseconds timeout) {
    while (size > 0) {
        ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
        if (n > 0) {
            data += n;
            size -= static_cast<std::size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            pollfd p{fd, POLLOUT, 0};
            int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
            if (r <= 0 || (p.revents & (POLLERR | POLLHUP | POLLNVAL))) return false;
            continue;
        }
        return false;
    }
    return true;
}

/// Reads what is available within the time left until `deadline`: > 0 bytes, 0 at EOF,
/// -1 on error or timeout.
ssize_t read_some(int fd, char* out, std::size_t size, Clock::time_point deadline) {
    while (true) {
        ssize_t n = ::recv(fd, out, size, 0);
        if (n >= 0) return n;
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        if (left <= 0) return -1;
        pollfd p{fd, POLLIN, 0};
        int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
        if (r < 0 && errno != EINTR) return -1;
    }
}

/// The normalised request for httplib: its bytes are read from memory; the answer is
/// written to the socket.
class BufferedSocketStream : public httplib::Stream {
public:
    BufferedSocketStream(const std::string& request, int fd, std::chrono::milliseconds write_timeout)
        : request_(request), fd_(fd), write_timeout_(write_timeout) {}

    bool is_readable() const override { return pos_ < request_.size(); }
    bool is_writable() const override { return !write_failed_; }
    ssize_t read(char* ptr, size_t size) override {
        std::size_t n = std::min(size, request_.size() - pos_);
        std::memcpy(ptr, request_.data() + pos_, n);
        pos_ += n;
        return static_cast<ssize_t>(n);
    }
    ssize_t write(const char* ptr, size_t size) override {
        if (write_failed_ || !write_all(fd_, ptr, size, write_timeout_)) {
            write_failed_ = true;
            return -1;
        }
        return static_cast<ssize_t>(size);
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override { address(true, ip, port); }
    void get_local_ip_and_port(std::string& ip, int& port) const override { address(false, ip, port); }
    socket_t socket() const override { return fd_; }
    bool write_failed() const { return write_failed_; }

private:
    void address(bool peer, std::string& ip, int& port) const {
        sockaddr_storage a{};
        socklen_t len = sizeof a;
        int r = peer ? ::getpeername(fd_, reinterpret_cast<sockaddr*>(&a), &len)
                     : ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
        if (r != 0) return;
        char host[NI_MAXHOST] = {};
        char serv[NI_MAXSERV] = {};
        if (::getnameinfo(reinterpret_cast<sockaddr*>(&a), len, host, sizeof host, serv, sizeof serv,
                          NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
            ip = host;
            port = std::atoi(serv);
        }
    }

    const std::string& request_;
    std::size_t pos_ = 0;
    int fd_;
    std::chrono::milliseconds write_timeout_;
    bool write_failed_ = false;
};

/// Decodes a chunked body from `in` starting at `pos`. Returns true when complete (pos then
/// points past the trailer); false when more bytes are needed. Throws EarlyAnswer.
bool decode_chunked(const std::string& in, std::size_t& pos, std::string& body, std::size_t max_body) {
    while (true) {
        auto eol = in.find('\n', pos);
        if (eol == std::string::npos) {
            if (in.size() - pos > 1024) throw EarlyAnswer{400, "a chunk-size line is longer than 1024 bytes", "body", {}};
            return false;
        }
        std::string line = in.substr(pos, eol - pos);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        auto semi = line.find(';');  // chunk extensions are ignored
        if (semi != std::string::npos) line.resize(semi);
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
        if (line.empty() || line.size() > 16 || line.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
            throw EarlyAnswer{400, "malformed chunk size in a chunked body", "body", {}};
        std::size_t size = std::stoull(line, nullptr, 16);
        if (size > max_body || body.size() + size > max_body)
            throw EarlyAnswer{413, "the request body is larger than " + std::to_string(max_body) + " bytes", "body", {}};
        if (size == 0) {
            // Trailer fields until a blank line; they are read and dropped.
            std::size_t p = eol + 1;
            while (true) {
                auto e = in.find('\n', p);
                if (e == std::string::npos) {
                    if (in.size() - p > 8192) throw EarlyAnswer{400, "the chunked trailer is too long", "body", {}};
                    return false;
                }
                bool blank = e == p || (e == p + 1 && in[p] == '\r');
                p = e + 1;
                if (blank) {
                    pos = p;
                    return true;
                }
            }
        }
        std::size_t data = eol + 1;
        if (in.size() < data + size + 1) return false;
        std::size_t after = data + size;
        std::size_t next;
        if (in[after] == '\n') next = after + 1;
        else if (in[after] == '\r') {
            if (in.size() < after + 2) return false;
            if (in[after + 1] != '\n') throw EarlyAnswer{400, "a chunk is not followed by CRLF", "body", {}};
            next = after + 2;
        } else {
            throw EarlyAnswer{400, "a chunk is longer than its size says", "body", {}};
        }
        body.append(in, data, size);
        pos = next;
    }
}

bool method_has_body(const std::string& m) { return m == "POST" || m == "PUT" || m == "PATCH"; }

}  // namespace

struct Transport::Impl {
    TransportLimits limits;
    Admit admit;
    Process process;
    Render render;

    int listen_fd = -1;
    int wake_pipe[2] = {-1, -1};
    std::atomic<bool> stopping{false};

    std::mutex mutex;
    std::condition_variable ready_cv;
    std::deque<std::unique_ptr<Connection>> ready;     ///< complete heads, waiting for a worker
    std::vector<std::unique_ptr<Connection>> returned; ///< back from workers, for the poller
    std::atomic<std::size_t> busy{0};                  ///< connections with a worker or queued

    ~Impl() {
        if (listen_fd >= 0) ::close(listen_fd);
        for (int fd : wake_pipe)
            if (fd >= 0) ::close(fd);
    }

    void wake() {
        char c = 1;
        [[maybe_unused]] auto n = ::write(wake_pipe[1], &c, 1);
    }

    std::string early_response(const EarlyAnswer& a) {
        std::string body;
        try {
            body = render(a);
        } catch (...) {
            body = "{\"status\":" + std::to_string(a.status) + "}";
        }
        std::string out = "HTTP/1.1 " + std::to_string(a.status) + " " + reason_of(a.status) + "\r\n";
        out += "Content-Type: application/problem+json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
        out += "Connection: close\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n";
        for (const auto& [k, v] : a.headers) out += k + ": " + v + "\r\n";
        out += "\r\n" + body;
        return out;
    }

    /// Answers and closes without using what the client still sends. A lingering close, as
    /// nginx does: the write side is shut first and the rest read and discarded until the
    /// client closes, for at most kLingerTime in all, kLingerIdle without a byte and
    /// kLingerBytes. A client that sends its whole body before reading (Python's urllib and
    /// requests do) then reads the answer, instead of a reset that would discard it.
    /// The poller passes linger = false: it never waits on one client.
    static constexpr auto kLingerTime = std::chrono::milliseconds(5000);
    static constexpr auto kLingerIdle = std::chrono::milliseconds(1000);
    static constexpr std::size_t kLingerBytes = std::size_t{256} << 20;
    void refuse(Connection& c, const EarlyAnswer& a, bool linger) {
        auto text = early_response(a);
        write_all(c.fd, text.data(), text.size(), std::chrono::milliseconds(linger ? 1000 : 0));
        if (!linger) return;
        ::shutdown(c.fd, SHUT_WR);
        char sink[65536];
        const auto end = Clock::now() + kLingerTime;
        std::size_t drained = 0;
        while (drained < kLingerBytes) {
            ssize_t n = read_some(c.fd, sink, sizeof sink, std::min(end, Clock::now() + kLingerIdle));
            if (n <= 0) break;
            drained += static_cast<std::size_t>(n);
        }
    }

    // --- the poller -------------------------------------------------------------------

    void serve() {
        std::map<int, std::unique_ptr<Connection>> waiting;
        std::vector<std::thread> workers;
        for (int w = 0; w < limits.workers; ++w) workers.emplace_back([this] { work_loop(); });
        std::vector<pollfd> fds;
        while (!stopping) {
            fds.clear();
            fds.push_back({wake_pipe[0], POLLIN, 0});
            fds.push_back({listen_fd, POLLIN, 0});
            auto now = Clock::now();
            auto next = now + std::chrono::seconds(1);
            for (auto& [fd, c] : waiting) {
                fds.push_back({fd, POLLIN, 0});
                next = std::min(next, c->deadline);
            }
            auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count();
            int r = ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long long>(wait_ms, 0) + 1));
            if (r < 0 && errno != EINTR) break;
            if (fds[0].revents & POLLIN) {
                char sink[256];
                while (::read(wake_pipe[0], sink, sizeof sink) > 0) {
                }
            }
            take_returned(waiting);
            if (fds[1].revents & POLLIN) accept_all(waiting);
            now = Clock::now();
            for (std::size_t k = 2; k < fds.size(); ++k) {
                auto it = waiting.find(fds[k].fd);
                if (it == waiting.end()) continue;
                if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) {
                    if (!read_head(*it->second, now)) {
                        waiting.erase(it);
                        continue;
                    }
                    if (find_head_end(it->second->buffer) != std::string::npos) {
                        dispatch(std::move(it->second));
                        waiting.erase(it);
                    }
                }
            }
            for (auto it = waiting.begin(); it != waiting.end();) {
                if (it->second->deadline <= now) {
                    if (!it->second->idle || !it->second->buffer.empty())
                        refuse(*it->second,
                               {408, "the request head did not arrive within " +
                                         std::to_string(limits.head_timeout.count()) + " ms",
                                "headers", {}},
                               false);
                    it = waiting.erase(it);
                } else {
                    ++it;
                }
            }
        }
        // Stop: no new connection or request is taken; the queued and running ones are answered.
        ::close(listen_fd);
        listen_fd = -1;
        waiting.clear();
        ready_cv.notify_all();
        for (auto& t : workers) t.join();
        std::lock_guard lock(mutex);
        returned.clear();
    }

    void take_returned(std::map<int, std::unique_ptr<Connection>>& waiting) {
        std::vector<std::unique_ptr<Connection>> back;
        {
            std::lock_guard lock(mutex);
            back.swap(returned);
        }
        for (auto& c : back) {
            int fd = c->fd;
            if (find_head_end(c->buffer) != std::string::npos) dispatch(std::move(c));
            else waiting[fd] = std::move(c);
        }
    }

    void accept_all(std::map<int, std::unique_ptr<Connection>>& waiting) {
        while (true) {
            int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
            if (fd < 0) return;  // EAGAIN, or a transient failure (EMFILE): try at the next wake
            auto c = std::make_unique<Connection>();
            c->fd = fd;
            c->deadline = Clock::now() + limits.head_timeout;
            if (waiting.size() + busy >= limits.max_connections) {
                refuse(*c, {503, "the server has too many open connections; retry shortly", "", {{"Retry-After", "1"}}},
                       false);
                continue;
            }
            int one = 1;
            ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            waiting[fd] = std::move(c);
        }
    }

    /// Reads what the socket has; false when the connection is over (closed, failed, refused).
    bool read_head(Connection& c, Clock::time_point now) {
        char chunk[8192];
        while (true) {
            ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
            if (n == 0) return false;
            if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
            if (c.idle) {
                // The next request begins: its head gets the full head time from now.
                c.idle = false;
                c.deadline = now + limits.head_timeout;
            }
            c.buffer.append(chunk, static_cast<std::size_t>(n));
            if (find_head_end(c.buffer) != std::string::npos) return true;
            if (c.buffer.size() > limits.head.max_head_bytes) {
                auto nl = c.buffer.find('\n');
                bool line_too_long = nl == std::string::npos || nl > limits.head.max_request_line;
                refuse(c, line_too_long ? EarlyAnswer{414, "the request line is too long", "path", {}}
                                        : EarlyAnswer{431, "the request head is larger than " +
                                                               std::to_string(limits.head.max_head_bytes) + " bytes",
                                                      "headers", {}},
                       false);
                return false;
            }
        }
    }

    void dispatch(std::unique_ptr<Connection> c) {
        ++busy;
        {
            std::lock_guard lock(mutex);
            ready.push_back(std::move(c));
        }
        ready_cv.notify_one();
    }

    // --- the workers ------------------------------------------------------------------

    void work_loop() {
        while (true) {
            std::unique_ptr<Connection> c;
            {
                std::unique_lock lock(mutex);
                ready_cv.wait(lock, [this] { return stopping || !ready.empty(); });
                if (ready.empty()) return;  // stopping, nothing left
                c = std::move(ready.front());
                ready.pop_front();
            }
            bool keep = false;
            try {
                keep = serve_connection(*c);
            } catch (...) {
                keep = false;  // nothing may end a worker; the connection is dropped
            }
            if (keep && !stopping) {
                c->idle = true;
                c->deadline = Clock::now() + limits.idle_timeout;
                std::lock_guard lock(mutex);
                returned.push_back(std::move(c));
            }
            --busy;
            if (keep) wake();
        }
    }

    /// Serves the requests whose heads are in the buffer; true when the connection stays open.
    bool serve_connection(Connection& c) {
        while (true) {
            std::size_t head_end = find_head_end(c.buffer);
            if (head_end == std::string::npos) return true;
            auto started = Clock::now();
            RequestHead head;
            try {
                head = parse_request_head(std::string_view(c.buffer).substr(0, head_end), limits.head);
            } catch (const HeadError& e) {
                refuse(c, {e.status, e.detail, e.field, {}}, true);
                return false;
            }
            if (auto refusal = admit(head)) {
                refuse(c, *refusal, true);
                return false;
            }
            std::string body;
            std::size_t end = head_end;
            try {
                end = read_body(c, head, head_end, started + limits.request_timeout, body);
            } catch (const EarlyAnswer& a) {
                refuse(c, a, true);
                return false;
            }
            std::string request = normalised(head, body);
            c.buffer.erase(0, end);
            bool close_connection = c.served + 1 >= limits.max_requests_per_connection || stopping;
            bool closed = false;
            BufferedSocketStream strm(request, c.fd, limits.write_timeout);
            bool ok = false;
            try {
                ok = process(strm, close_connection, closed);
            } catch (...) {
                ok = false;
            }
            ++c.served;
            if (!ok || closed || close_connection || strm.write_failed()) return false;
        }
    }

    /// Reads the body after the head into `body`; returns the offset in the buffer where the
    /// request ends. Throws EarlyAnswer (413, 400, 408).
    std::size_t read_body(Connection& c, const RequestHead& head, std::size_t head_end, Clock::time_point deadline,
                          std::string& body) {
        const std::size_t max = limits.max_body_bytes;
        if (head.content_length && *head.content_length > max)
            throw EarlyAnswer{413, "the request body is larger than " + std::to_string(max) + " bytes", "body", {}};
        if (!head.chunked && head.content_length.value_or(0) == 0) return head_end;
        if (auto expect = head.header("Expect"); expect && iequals(*expect, "100-continue")) {
            static const std::string go = "HTTP/1.1 100 Continue\r\n\r\n";
            if (!write_all(c.fd, go.data(), go.size(), limits.write_timeout))
                throw EarlyAnswer{400, "the client stopped reading", "body", {}};
        }
        char chunk[16384];
        auto read_more = [&] {
            ssize_t n = read_some(c.fd, chunk, sizeof chunk, deadline);
            if (n <= 0)
                throw EarlyAnswer{n == 0 ? 400 : 408, n == 0 ? "the connection closed before the body was complete"
                                                             : "the request body did not arrive in time",
                                  "body", {}};
            c.buffer.append(chunk, static_cast<std::size_t>(n));
        };
        if (!head.chunked) {
            const std::size_t need = head_end + *head.content_length;
            while (c.buffer.size() < need) read_more();
            body.assign(c.buffer, head_end, *head.content_length);
            return need;
        }
        std::size_t pos = head_end;
        while (!decode_chunked(c.buffer, pos, body, max)) {
            read_more();
        }
        return pos;
    }

    static std::string normalised(const RequestHead& head, const std::string& body) {
        std::string out = head.method + " " + head.target + " " + head.version + "\r\n";
        for (const auto& [k, v] : head.headers) {
            if (iequals(k, "Content-Length") || iequals(k, "Transfer-Encoding") || iequals(k, "Expect")) continue;
            out += k + ": " + v + "\r\n";
        }
        // A POST without a body is a POST with an empty one (curl -X POST sends no length).
        if (!body.empty() || method_has_body(head.method)) out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
        out += "\r\n";
        out += body;
        return out;
    }
};

Transport::Transport(TransportLimits limits, Admit admit, Process process, Render render)
    : impl_(std::make_unique<Impl>()) {
    impl_->limits = limits;
    impl_->admit = std::move(admit);
    impl_->process = std::move(process);
    impl_->render = std::move(render);
    if (::pipe2(impl_->wake_pipe, O_NONBLOCK | O_CLOEXEC) != 0) throw std::runtime_error("cannot create a pipe");
}

Transport::~Transport() = default;

int Transport::bind(const std::string& host, int port) {
    auto fail = [&](const std::string& why) {
        return std::runtime_error("cannot listen on " + host + ":" + std::to_string(port) + " (" + why + ")");
    };
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    const std::string service = std::to_string(port);
    if (int e = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); e != 0) throw fail(gai_strerror(e));
    std::string why = "no address";
    for (addrinfo* a = found; a; a = a->ai_next) {
        int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) continue;
        // SO_REUSEADDR only (not SO_REUSEPORT): a second server on the same port must fail.
        int one = 1;
        ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, impl_->limits.backlog) == 0) {
            sockaddr_storage bound{};
            socklen_t len = sizeof bound;
            ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
            int p = bound.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                                                : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
            ::freeaddrinfo(found);
            impl_->listen_fd = fd;
            return p;
        }
        why = std::strerror(errno);
        ::close(fd);
    }
    ::freeaddrinfo(found);
    throw fail(why);
}

void Transport::serve() {
    if (impl_->listen_fd < 0) throw std::runtime_error("serve() before bind()");
    impl_->serve();
}

void Transport::stop() {
    impl_->stopping = true;
    impl_->ready_cv.notify_all();
    impl_->wake();
}

}  // namespace rockdem::http
