#include "http/http_server.hpp"

#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <algorithm>
#include <cctype>

#include <httplib.h>

#include "jobs/openapi.hpp"
#include "jobs/problem.hpp"

namespace rockdem::http {

namespace {

constexpr const char* kProblemType = "application/problem+json";

const char* title_of(int status) {
    switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 422: return "Unprocessable Content";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return status >= 500 ? "Internal Server Error" : "Client Error";
    }
}

void send_problem(httplib::Response& res, const jobs::Problem& p) {
    res.status = p.status;
    res.set_content(jobs::problem_json(p).dump(), kProblemType);
}

void send(httplib::Response& res, const jobs::Reply& r) {
    res.status = r.status;
    for (const auto& [k, v] : r.headers) res.set_header(k, v);
    if (!r.content_type.empty()) res.set_content(r.raw_body, r.content_type);
    else res.set_content(r.body.dump(), "application/json");
}

/// Compares without an early exit, so the token cannot be guessed from response times.
bool same_secret(const std::string& a, const std::string& b) {
    unsigned char diff = a.size() == b.size() ? 0 : 1;
    for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
        unsigned char x = k < a.size() ? static_cast<unsigned char>(a[k]) : 0;
        unsigned char y = k < b.size() ? static_cast<unsigned char>(b[k]) : 0;
        diff |= static_cast<unsigned char>(x ^ y);
    }
    return diff == 0;
}

/// The media type without parameters, lower-case ("application/json; charset=utf-8" → "application/json").
std::string media_type(const httplib::Request& req) {
    std::string v = req.get_header_value("Content-Type");
    auto semi = v.find(';');
    if (semi != std::string::npos) v.resize(semi);
    while (!v.empty() && v.back() == ' ') v.pop_back();
    for (auto& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return v;
}

void require_media_type(const httplib::Request& req, std::initializer_list<const char*> accepted) {
    if (!req.has_header("Content-Type")) return;  // curl -d without -H: take the route's type
    std::string type = media_type(req);
    std::string list;
    for (const char* a : accepted) {
        if (type == a) return;
        list += (list.empty() ? "" : ", ") + std::string(a);
    }
    throw jobs::Problem(415, title_of(415), "Content-Type '" + type + "' is not accepted here; send " + list,
                        {{"Content-Type", "must be one of " + list}});
}

}  // namespace

struct HttpServer::Impl {
    jobs::Api& api;
    ServerOptions options;
    httplib::Server server;
    int port = -1;

    Impl(jobs::Api& a, ServerOptions o) : api(a), options(std::move(o)) {}

    void check_token(const httplib::Request& req) const {
        if (!options.token) return;
        const std::string prefix = "Bearer ";
        std::string header = req.get_header_value("Authorization");
        bool ok = header.size() > prefix.size() && header.compare(0, prefix.size(), prefix) == 0 &&
                  same_secret(header.substr(prefix.size()), *options.token);
        if (!ok) throw jobs::Problem(401, title_of(401), "this request changes the store: send Authorization: Bearer <token>");
    }

    using Route = std::function<jobs::Reply(const httplib::Request&)>;

    /// Wraps a route: authorisation of mutating requests, Problem → problem+json, anything
    /// else → 500 problem+json naming the failure (the server stays up).
    httplib::Server::Handler wrap(Route route, bool mutating) {
        return [this, route = std::move(route), mutating](const httplib::Request& req, httplib::Response& res) {
            try {
                if (mutating) check_token(req);
                send(res, route(req));
            } catch (const jobs::Problem& p) {
                if (p.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"rockdem\"");
                send_problem(res, p);
            } catch (const std::exception& e) {
                send_problem(res, jobs::Problem(500, title_of(500), e.what()));
            }
        };
    }

    void add_routes() {
        auto& s = server;
        auto& a = api;
        s.Get("/healthz", wrap([&a](auto&) { return a.health(); }, false));
        s.Get("/openapi.json", wrap([](auto&) { return jobs::Reply{200, jobs::openapi_document(), {}, {}, {}}; }, false));
        s.Post("/jobs", wrap([&a](const httplib::Request& r) {
                   require_media_type(r, {"application/json"});
                   std::optional<std::string> key;
                   if (r.has_header("Idempotency-Key")) key = r.get_header_value("Idempotency-Key");
                   return a.submit_job(r.body, key, r.params);
               }, true));
        s.Get("/jobs", wrap([&a](auto& r) { return a.list_jobs(r.params); }, false));
        s.Get(R"(/jobs/(\d+))", wrap([&a](auto& r) { return a.get_job(r.matches[1], r.params); }, false));
        s.Post(R"(/jobs/(\d+)/cancel)", wrap([&a](auto& r) { return a.cancel_job(r.matches[1], r.params); }, true));
        s.Get("/runs", wrap([&a](auto& r) { return a.list_runs(r.params); }, false));
        s.Post("/runs/import", wrap([&a](const httplib::Request& r) {
                   require_media_type(r, {"text/csv", "text/plain", "application/octet-stream"});
                   return a.import_run(r.body, r.params);
               }, true));
        s.Get(R"(/runs/(\d+))", wrap([&a](auto& r) { return a.get_run(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/curve)", wrap([&a](auto& r) { return a.run_curve(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/events)", wrap([&a](auto& r) { return a.run_events(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/bursts)", wrap([&a](auto& r) { return a.run_bursts(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/stats)", wrap([&a](auto& r) { return a.run_stats(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/paraview)", wrap([&a](auto& r) { return a.run_paraview(r.matches[1], r.params); }, false));
    }

    void add_static() {
        if (options.web_dir.empty()) return;
        // The page's third-party modules (web/package.json), each from its folder under
        // node_modules; nothing else there is served. The specific mounts first: httplib
        // tries mount points in order.
        static const std::pair<const char*, const char*> vendor[] = {
            {"/vendor/uplot", "uplot/dist"},   // uPlot.esm.js, uPlot.min.css
            {"/vendor/three", "three/build"},  // three.module.js, three.core.js
        };
        for (const auto& [at, folder] : vendor) {
            auto dir = options.web_dir / "node_modules" / folder;
            if (std::filesystem::is_directory(dir)) server.set_mount_point(at, dir.string());
        }
        server.set_mount_point("/", options.web_dir.string());
        server.set_file_extension_and_mimetype_mapping("js", "text/javascript");
        server.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
        server.set_file_extension_and_mimetype_mapping("css", "text/css");
        server.set_file_extension_and_mimetype_mapping("html", "text/html");
    }

    void configure() {
        const int threads = options.threads;
        server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
        server.set_payload_max_length(options.max_body_bytes);
        server.set_read_timeout(options.read_timeout);
        server.set_write_timeout(options.write_timeout);
        server.set_keep_alive_timeout(options.keep_alive_timeout.count());
        server.set_default_headers({{"X-Content-Type-Options", "nosniff"}, {"Cache-Control", "no-store"}});
        // No response compression. Browsers ask for brotli first, and Debian's httplib
        // compresses at brotli's top quality: a 4 MB page of events took 40 s on the shared
        // two-core machine instead of 1.5 s uncompressed, and three.js's 1.5 MB module 17 s.
        // The service listens on loopback or a local network, where bytes are cheap. The
        // request is httplib's own non-const object; dropping its Accept-Encoding before
        // routing turns compression off for routes and static files alike.
        server.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
            const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
            return httplib::Server::HandlerResponse::Unhandled;
        });
        // Errors httplib answers itself (no route, 413, a malformed request) get a problem body
        // too; answers that already have one pass through.
        server.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request& req, httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            std::string detail = res.status == 404   ? "no resource at " + req.method + " " + req.path
                                 : res.status == 413 ? "the request body is larger than this server accepts"
                                 : res.status == 400 ? "malformed request (a POST needs a Content-Length, 0 for no body)"
                                                     : std::string("the request could not be served");
            send_problem(res, jobs::Problem(res.status, title_of(res.status), detail));
            return httplib::Server::HandlerResponse::Handled;
        }));
        server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unknown failure";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            send_problem(res, jobs::Problem(500, title_of(500), what));
        });
        server.set_logger([](const httplib::Request& req, const httplib::Response& res) {
            if (req.method == "GET" && res.status < 400) return;  // polling would flood the log
            std::cerr << ("rockdem serve: " + req.method + " " + req.path + " -> " + std::to_string(res.status) + "\n");
        });
        add_static();
        add_routes();
    }
};

HttpServer::HttpServer(jobs::Api& api, ServerOptions options) : impl_(std::make_unique<Impl>(api, std::move(options))) {
    impl_->configure();
}

HttpServer::~HttpServer() = default;

void HttpServer::bind() {
    auto& o = impl_->options;
    if (o.port == 0) {
        impl_->port = impl_->server.bind_to_any_port(o.host);
    } else if (impl_->server.bind_to_port(o.host, o.port)) {
        impl_->port = o.port;
    }
    if (impl_->port <= 0)
        throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) +
                                 " (address in use, not local, or not permitted)");
}

int HttpServer::bound_port() const { return impl_->port; }

void HttpServer::serve() { impl_->server.listen_after_bind(); }

void HttpServer::stop() { impl_->server.stop(); }

std::filesystem::path find_web_dir(const std::optional<std::filesystem::path>& requested) {
    namespace fs = std::filesystem;
    auto has_page = [](const fs::path& d) { return fs::is_regular_file(d / "index.html"); };
    if (requested) {
        if (!has_page(*requested))
            throw std::invalid_argument("--web " + requested->string() + ": no index.html in that directory");
        return fs::absolute(*requested);
    }
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("ROCKDEM_WEB_DIR")) candidates.emplace_back(env);
    std::error_code ec;
    auto exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "rockdem" / "web");
    for (const auto& c : candidates)
        if (has_page(c)) return fs::absolute(c);
    return {};
}

}  // namespace rockdem::http
