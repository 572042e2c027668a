#pragma once
// `rockdem serve`'s transport: cpp-httplib routes mapped onto jobs::Api, the static page,
// request limits, bearer-token authorisation of mutating requests, and problem+json for every
// error httplib itself answers (unknown route, body too large, bad request line).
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
    std::size_t max_body_bytes = 1 << 20;           ///< larger bodies get 413
    std::chrono::seconds read_timeout{10};          ///< a client that stalls this long is dropped
    std::chrono::seconds write_timeout{30};
    std::chrono::seconds keep_alive_timeout{5};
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
