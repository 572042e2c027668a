#include "http/http_server.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <algorithm>
#include <cctype>
#include <regex>
#include <set>

#include <httplib.h>

#include "http/static_files.hpp"
#include "http/transport.hpp"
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

/// Serialises without throwing: a string that is not UTF-8 (it should never reach here: the
/// transport refuses such requests) is written with U+FFFD rather than ending the process.
std::string dump_safely(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void send_problem(httplib::Response& res, const jobs::Problem& p) {
    res.status = p.status;
    for (const auto& [k, v] : p.headers) res.set_header(k, v);
    res.set_content(dump_safely(jobs::problem_json(p)), kProblemType);
}

/// A failure that is no client's fault (a bug, the store failing): logged with the request and
/// its cause; the answer says neither, since the cause may name paths on this machine.
void send_internal_error(const httplib::Request& req, httplib::Response& res, const std::string& cause) {
    std::cerr << ("rockdem serve: " + req.method + " " + req.path + " failed: " + cause + "\n");
    send_problem(res, jobs::Problem(500, title_of(500), "the server failed to answer this request; its log says why"));
}

/// One piece of a streamed answer into httplib's sink. A failure half-way can no longer
/// become a problem answer (the status is sent): it is logged and the connection dropped, so
/// the client sees a truncated answer, never a complete-looking wrong one.
bool write_piece(const std::function<bool(std::string&)>& stream, httplib::DataSink& sink, bool& more) {
    std::string piece;
    try {
        more = stream(piece);
    } catch (const std::exception& e) {
        std::cerr << ("rockdem serve: a streamed answer failed half-way: " + std::string(e.what()) + "\n");
        return false;
    }
    return piece.empty() || sink.write(piece.data(), piece.size());
}

void send(httplib::Response& res, const jobs::Reply& r) {
    res.status = r.status;
    for (const auto& [k, v] : r.headers) res.set_header(k, v);
    if (r.stream) {
        auto stream = r.stream;
        if (r.stream_length) {
            res.set_content_provider(static_cast<std::size_t>(*r.stream_length), r.content_type.c_str(),
                                     [stream](std::size_t, std::size_t, httplib::DataSink& sink) {
                                         bool more = true;
                                         return write_piece(stream, sink, more);
                                     });
        } else {
            res.set_chunked_content_provider(r.content_type.c_str(), [stream](std::size_t, httplib::DataSink& sink) {
                bool more = true;
                if (!write_piece(stream, sink, more)) return false;
                if (!more) sink.done();
                return true;
            });
        }
    } else {
        std::string type = r.content_type.empty() ? "application/json" : r.content_type;
        std::string body = r.content_type.empty() ? dump_safely(r.body) : r.raw_body;
        if (!r.hold) {
            res.set_content(std::move(body), type);
            return;
        }
        // httplib drops its content provider, and with it what the reply holds (a work slot),
        // once the answer is written.
        auto text = std::make_shared<const std::string>(std::move(body));
        res.set_content_provider(text->size(), type.c_str(),
                                 [text, hold = r.hold](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                                     return sink.write(text->data() + offset, length);
                                 });
    }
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

/// `Authorization: Bearer <token>` with the scheme in any case (RFC 9110 §11.1).
bool bearer_matches(const std::string& header, const std::string& token) {
    auto space = header.find(' ');
    if (space == std::string::npos || !iequals(std::string_view(header).substr(0, space), "Bearer")) return false;
    auto credentials = header.substr(header.find_first_not_of(' ', space) == std::string::npos
                                         ? header.size()
                                         : header.find_first_not_of(' ', space));
    return !credentials.empty() && same_secret(credentials, token);
}

const char* kTokenDetail = "this request changes the store: send Authorization: Bearer <token>";

/// A method that may change the store (everything but reads) needs the token.
bool mutating_method(const std::string& method) { return method != "GET" && method != "HEAD"; }

/// httplib's router and response writer, fed one request at a time by the transport.
struct Router : httplib::Server {
    // httplib writes a content provider's answer only while its server "runs", which it tells
    // by a valid listening socket; this one never listens (the transport owns the sockets), so
    // it holds a descriptor of /dev/null instead, never used for anything else.
    Router() { svr_sock_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC); }
    ~Router() override {
        socket_t fd = svr_sock_.exchange(INVALID_SOCKET);
        if (fd != INVALID_SOCKET) ::close(fd);
    }
    Router(const Router&) = delete;
    Router& operator=(const Router&) = delete;

    bool serve_one(httplib::Stream& strm, bool close_connection, bool& connection_closed) {
        return process_request(strm, close_connection, connection_closed, nullptr);
    }
};

/// A route the API serves: its path pattern and methods, for 405 answers.
struct KnownRoute {
    std::regex pattern;
    std::string methods;
};

}  // namespace

struct HttpServer::Impl {
    jobs::Api& api;
    ServerOptions options;
    Router server;
    std::unique_ptr<Transport> transport;
    StaticFiles files;
    std::vector<KnownRoute> known;
    int port = -1;

    Impl(jobs::Api& a, ServerOptions o) : api(a), options(std::move(o)) {}

    void check_token(const httplib::Request& req) const {
        if (!options.token) return;
        if (!bearer_matches(req.get_header_value("Authorization"), *options.token))
            throw jobs::Problem(401, title_of(401), kTokenDetail);
    }

    /// Before the body is read: what no route could serve is refused unread (and the
    /// connection closed), and so is a mutating request without the token.
    std::optional<EarlyAnswer> admit(const RequestHead& head) const {
        // httplib answers a method it does not know itself, without reading the body, and
        // would keep the connection open with those bytes still to come.
        static const std::set<std::string> methods = {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH", "TRACE", "CONNECT"};
        if (!methods.count(head.method))
            return EarlyAnswer{400, "the method " + head.method + " is not known here", "method", {}};
        if (auto key = head.header("Idempotency-Key"); key && key->empty())
            return EarlyAnswer{400, "the Idempotency-Key header is empty: send a key or no header", "Idempotency-Key", {}};
        // httplib would parse a multipart body before any route could refuse its type.
        if (auto type = head.header("Content-Type"); type && type->size() >= 10 && iequals(type->substr(0, 10), "multipart/"))
            return EarlyAnswer{415, "multipart bodies are not accepted; send the route's own type (application/json, text/csv)",
                               "Content-Type", {}};
        if (!options.token || !mutating_method(head.method)) return std::nullopt;
        if (bearer_matches(head.header("Authorization").value_or(""), *options.token)) return std::nullopt;
        return EarlyAnswer{401, kTokenDetail, "Authorization", {{"WWW-Authenticate", "Bearer realm=\"rockdem\""}}};
    }

    /// The methods a path is served with ("" when it is no known path).
    std::string allowed_methods(const std::string& path) const {
        for (const auto& r : known)
            if (std::regex_match(path, r.pattern)) return r.methods;
        if (files.find(path)) return "GET, HEAD";
        return {};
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
            } catch (const store::StoreError& e) {
                auto p = jobs::store_unavailable_problem(e);
                if (!p) {
                    send_internal_error(req, res, e.what());
                    return;
                }
                // The machine's trouble (a full disk, a lock), not a bug: logged with the path,
                // answered with SQLite's words only.
                std::cerr << ("rockdem serve: " + req.method + " " + req.path + " failed: " + e.what() + "\n");
                send_problem(res, *p);
            } catch (const std::exception& e) {
                send_internal_error(req, res, e.what());
            }
        };
    }

    void add_routes() {
        auto& s = server;
        auto& a = api;
        for (auto [pattern, methods] : std::initializer_list<std::pair<const char*, const char*>>{
                 {"/healthz", "GET, HEAD"}, {"/openapi.json", "GET, HEAD"}, {"/jobs", "GET, HEAD, POST"},
                 {R"(/jobs/(\d+))", "GET, HEAD"}, {R"(/jobs/(\d+)/cancel)", "POST"}, {"/runs", "GET, HEAD"},
                 {"/runs/import", "POST"}, {R"(/runs/(\d+))", "GET, HEAD"}, {R"(/runs/(\d+)/curve)", "GET, HEAD"},
                 {R"(/runs/(\d+)/events)", "GET, HEAD"}, {R"(/runs/(\d+)/bursts)", "GET, HEAD"},
                 {R"(/runs/(\d+)/stats)", "GET, HEAD"}, {R"(/runs/(\d+)/precursors)", "GET, HEAD"},
                 {R"(/runs/(\d+)/paraview)", "GET, HEAD"},
                 {"/ensembles", "GET, HEAD, POST"}, {R"(/ensembles/(\d+))", "GET, HEAD"},
                 {R"(/ensembles/(\d+)/stats)", "GET, HEAD"}, {"/scaling", "GET, HEAD"}})
            known.push_back({std::regex(pattern), methods});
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
        s.Get(R"(/runs/(\d+)/precursors)", wrap([&a](auto& r) { return a.run_precursors(r.matches[1], r.params); }, false));
        s.Get(R"(/runs/(\d+)/paraview)", wrap([&a](auto& r) { return a.run_paraview(r.matches[1], r.params); }, false));
        s.Post("/ensembles", wrap([&a](const httplib::Request& r) {
                   require_media_type(r, {"application/json"});
                   std::optional<std::string> key;
                   if (r.has_header("Idempotency-Key")) key = r.get_header_value("Idempotency-Key");
                   return a.submit_ensemble(r.body, key, r.params);
               }, true));
        s.Get("/ensembles", wrap([&a](auto& r) { return a.list_ensembles(r.params); }, false));
        s.Get(R"(/ensembles/(\d+))", wrap([&a](auto& r) { return a.get_ensemble(r.matches[1], r.params); }, false));
        s.Get(R"(/ensembles/(\d+)/stats)", wrap([&a](auto& r) { return a.ensemble_stats(r.matches[1], r.params); }, false));
        s.Get("/scaling", wrap([&a](auto& r) { return a.scaling(r.params); }, false));
    }

    /// The page's own files only (static_files.hpp), after every API route.
    void add_static() {
        if (options.web_dir.empty()) return;
        files = StaticFiles::scan(options.web_dir);
        server.Get(".*", [this](const httplib::Request& req, httplib::Response& res) {
            auto file = files.find(req.path);
            std::string content;
            if (!file || !read_whole_file(file->path, content)) {
                res.status = 404;  // the error handler answers (405 for a known path, else 404)
                return;
            }
            res.set_content(std::move(content), file->media_type.c_str());
        });
    }

    void configure() {
        TransportLimits limits;
        limits.max_body_bytes = options.max_body_bytes;
        limits.head_timeout = options.head_timeout;
        limits.request_timeout = options.request_timeout;
        limits.idle_timeout = options.keep_alive_timeout;
        limits.write_timeout = options.write_timeout;
        limits.max_connections = options.max_connections;
        limits.backlog = options.backlog;
        limits.workers = options.threads;
        transport = std::make_unique<Transport>(
            limits, [this](const RequestHead& h) { return admit(h); },
            [this](httplib::Stream& strm, bool close, bool& closed) { return server.serve_one(strm, close, closed); },
            [](const EarlyAnswer& a) {
                std::vector<config::FieldError> errors;
                if (!a.field.empty()) errors.push_back({a.field, a.detail});
                return dump_safely(jobs::problem_json(jobs::Problem(a.status, title_of(a.status), a.detail, errors)));
            });
        server.set_payload_max_length(options.max_body_bytes);
        // What httplib writes in Keep-Alive headers: the transport's policy.
        server.set_keep_alive_timeout(std::max<long>(1, static_cast<long>(options.keep_alive_timeout.count() / 1000)));
        server.set_keep_alive_max_count(limits.max_requests_per_connection);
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
        server.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            if (res.status == 404) {
                // No handler for this method: a known path answers 405 and says what it serves.
                std::string allow = allowed_methods(req.path);
                if (!allow.empty()) {
                    res.set_header("Allow", allow);
                    send_problem(res, jobs::Problem(405, title_of(405),
                                                    req.method + " is not served at " + req.path + "; use " + allow));
                    return httplib::Server::HandlerResponse::Handled;
                }
            }
            std::string detail = res.status == 404   ? "no resource at " + req.method + " " + req.path
                                 : res.status == 413 ? "the request body is larger than this server accepts"
                                 : res.status == 400 ? "malformed request (a POST needs a Content-Length, 0 for no body)"
                                                     : std::string("the request could not be served");
            send_problem(res, jobs::Problem(res.status, title_of(res.status), detail));
            return httplib::Server::HandlerResponse::Handled;
        }));
        server.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unknown failure";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            send_internal_error(req, res, what);
        });
        server.set_logger([](const httplib::Request& req, const httplib::Response& res) {
            if (req.method == "GET" && res.status < 400) return;  // polling would flood the log
            std::cerr << ("rockdem serve: " + req.method + " " + req.path + " -> " + std::to_string(res.status) + "\n");
        });
        add_routes();
        add_static();  // its catch-all GET comes after every API route
    }
};

HttpServer::HttpServer(jobs::Api& api, ServerOptions options) : impl_(std::make_unique<Impl>(api, std::move(options))) {
    impl_->configure();
}

HttpServer::~HttpServer() = default;

void HttpServer::bind() { impl_->port = impl_->transport->bind(impl_->options.host, impl_->options.port); }

int HttpServer::bound_port() const { return impl_->port; }

void HttpServer::serve() { impl_->transport->serve(); }

void HttpServer::stop() { impl_->transport->stop(); }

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
