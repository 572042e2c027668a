#pragma once
// `rockdem serve`'s HTTP layer: cpp-httplib routes mapped onto jobs::Api, the page's own files,
// bearer-token authorisation of mutating requests (decided before their body is read), 405
// with Allow for a known path asked with the wrong method, and problem+json for every error.
// Sockets, limits and threads are the transport's (transport.hpp), not httplib's.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "jobs/api.hpp"

namespace rockdem::http {

struct ServerOptions {
    std::string host = "127.0.0.1";     ///< loopback unless the operator says otherwise
    int port = 8080;                    ///< 0 = any free port (see bound_port())
    /// When set, POST requests need `Authorization: Bearer <token>` (401 otherwise).
    std::optional<std::string> token;
    /// The page (web/); empty = serve the API only.
    std::filesystem::path web_dir;
    std::size_t max_body_bytes = 1 << 20;           ///< larger bodies get 413, whatever the framing
    std::chrono::milliseconds head_timeout{10000};  ///< to send a request's head, from connect
    std::chrono::milliseconds request_timeout{30000};  ///< to send its body, after the head
    std::chrono::milliseconds write_timeout{30000};  ///< a client that reads nothing this long is dropped
    std::chrono::milliseconds keep_alive_timeout{5000};  ///< an idle connection is closed after this
    std::size_t max_connections = 2048;             ///< open connections at once; more get 503
    int backlog = 1024;                             ///< connections the kernel queues before accept
    int threads = 16;                               ///< request threads (never run simulations)
};

class HttpServer {
public:
    HttpServer(jobs::Api& api, ServerOptions options);
    ~HttpServer();

    /// Binds the socket; throws std::runtime_error naming host and port when it cannot.
    void bind();
    int bound_port() const;
    /// Serves until stop() (from any thread). Requests in progress finish first.
    void serve();
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The page's directory: `requested` when given (must hold index.html), else the first of
/// $ROCKDEM_WEB_DIR and `<directory of the executable>/../share/rockdem/web` that holds one —
/// the build tree (build/service/rockdem, build/share/rockdem/web) and an install
/// (<prefix>/bin/rockdem, <prefix>/share/rockdem/web) alike; never the source tree. Empty when
/// none exists.
std::filesystem::path find_web_dir(const std::optional<std::filesystem::path>& requested);

}  // namespace rockdem::http
