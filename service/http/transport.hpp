#pragma once
// The connection layer under httplib. cpp-httplib 0.11 (Debian's build) gives each connection a
// pool thread from accept to close, listens with a backlog of 5, and limits neither the time to
// send a head nor the size of a chunked body; so the service owns its sockets instead:
//
// - one poller thread accepts (backlog `backlog`) and reads request heads of every connection,
//   new or idle keep-alive, without a thread each: a slow or idle client holds only a buffer;
// - a head must be complete within `head_timeout` and `max_head_bytes`, or the client gets
//   408/431 and is closed;
// - a complete head goes to one of `workers` threads, which checks it (request_head.hpp),
//   asks `admit` (authorisation, before any body byte is read), reads the body within
//   `max_body_bytes` whatever its framing (Content-Length or chunked) and the whole request
//   within `request_timeout`, and hands httplib one normalised request (Content-Length framed)
//   to route and answer;
// - the connection then goes back to the poller, or is closed.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <httplib.h>

#include "http/request_head.hpp"

namespace rockdem::http {

struct TransportLimits {
    HeadLimits head;
    std::size_t max_body_bytes = 1 << 20;
    std::chrono::milliseconds head_timeout{10000};     ///< accept (or first byte after idle) → end of head
    std::chrono::milliseconds request_timeout{30000};  ///< head complete → body read
    std::chrono::milliseconds idle_timeout{5000};      ///< keep-alive connection with no request
    std::chrono::milliseconds write_timeout{30000};    ///< a client that reads nothing this long is dropped
    std::size_t max_connections = 2048;                ///< open connections; more are answered 503
    int backlog = 1024;                                ///< listen(2) queue
    int workers = 16;                                  ///< threads that run complete requests
    std::size_t max_requests_per_connection = 1000;
};

/// An answer the transport sends itself (a refused head, a refused body), as problem+json.
struct EarlyAnswer {
    int status;
    std::string detail;
    std::string field;
    std::vector<std::pair<std::string, std::string>> headers;
};

class Transport {
public:
    /// Decides on a checked head before its body is read; an answer refuses the request.
    using Admit = std::function<std::optional<EarlyAnswer>(const RequestHead&)>;
    /// Serves one normalised request read from `strm` (httplib's Server::process_request).
    using Process = std::function<bool(httplib::Stream& strm, bool close_connection, bool& connection_closed)>;
    /// Renders an early answer's problem+json body.
    using Render = std::function<std::string(const EarlyAnswer&)>;

    Transport(TransportLimits limits, Admit admit, Process process, Render render);
    ~Transport();
    Transport(const Transport&) = delete;
    Transport& operator=(const Transport&) = delete;

    /// Binds and listens; port 0 = any free port. Returns the bound port; throws
    /// std::runtime_error naming host and port.
    int bind(const std::string& host, int port);
    /// Serves until stop(); requests already being served are answered first.
    void serve();
    /// From any thread.
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace rockdem::http
