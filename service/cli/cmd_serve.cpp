// `rockdem serve`: the HTTP service (service/http) over the job queue (service/jobs) and the
// store. SIGTERM and SIGINT stop it gracefully: the listener closes, requests in progress
// finish, running jobs are interrupted at their next step boundary and settled (JobQueue).
#include <arpa/inet.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <pthread.h>
#include <thread>

#include "cli_store.hpp"
#include "command.hpp"
#include "http/http_server.hpp"
#include "jobs/api.hpp"
#include "jobs/job_queue.hpp"
#include "store/store.hpp"

namespace rockdem::cli {

namespace {

void say(const std::string& text) { std::cerr << ("rockdem serve: " + text + "\n") << std::flush; }

std::string join_ids(const std::vector<int64_t>& ids) {
    std::string s;
    for (auto id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
    return s;
}

void report_recovery(const store::RecoveryReport& r) {
    if (!r.interrupted_runs.empty()) say("runs left running by a dead process, now interrupted: " + join_ids(r.interrupted_runs));
    if (!r.requeued_jobs.empty()) say("jobs of a dead process put back in the queue: " + join_ids(r.requeued_jobs));
    if (!r.failed_jobs.empty()) say("jobs of a dead process failed (second attempt died too): " + join_ids(r.failed_jobs));
    if (!r.cancelled_jobs.empty()) say("jobs of a dead process whose cancel was requested, now cancelled: " + join_ids(r.cancelled_jobs));
}

/// 127.0.0.0/8, ::1 and "localhost": addresses no other machine can reach.
bool is_loopback(const std::string& host) {
    if (host == "localhost") return true;
    in_addr v4{};
    if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
    in6_addr v6{};
    if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
    return false;
}

/// The first line of the token file, without trailing white space.
std::string read_token_file(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw UsageError("--token-file " + path.string() + ": cannot be read");
    std::string token;
    std::getline(in, token);
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
    if (token.empty()) throw UsageError("--token-file " + path.string() + ": the first line is empty");
    struct stat st{};
    if (stat(path.c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)))
        say("warning: the token file " + path.string() + " is readable by other users (chmod 600 it)");
    return token;
}

/// --token-file, --token, then $ROCKDEM_TOKEN; nullopt when none is given.
std::optional<std::string> token_of(const Args& args) {
    if (args.has("token-file") && args.has("token")) throw UsageError("give --token-file or --token, not both");
    if (auto f = args.get("token-file")) return read_token_file(*f);
    if (auto t = args.get("token")) {
        if (t->empty()) throw UsageError("--token: the token must not be empty");
        return *t;
    }
    if (const char* env = std::getenv("ROCKDEM_TOKEN"); env && *env) return std::string(env);
    return std::nullopt;
}

/// The signals that stop the service are blocked in every thread and taken by sigwait in one:
/// no async-signal-safety concerns, and the stop runs as ordinary code.
sigset_t stop_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    return set;
}

/// The exports and heavy reads that may run at once. A heavy request holds a request thread
/// for as long as its answer is written, so their slots together must be fewer than the
/// threads: the rest are always free for /healthz and light reads, however many heavy requests
/// arrive (those past their slots are refused at once). By default an eighth and a half of the
/// threads (2 and 8 of 16).
void set_work_slots(const Args& args, int threads, jobs::ApiOptions& api) {
    api.max_exports = static_cast<std::size_t>(args.get_int("max-exports", std::max(1, threads / 8), 1, 1024));
    api.max_heavy_reads = static_cast<std::size_t>(args.get_int("max-heavy-reads", std::max(1, threads / 2), 1, 1024));
    const std::size_t heavy = api.max_exports + api.max_heavy_reads;
    if (heavy >= static_cast<std::size_t>(threads))
        throw UsageError("--threads " + std::to_string(threads) + ": the slots of --max-exports (" +
                         std::to_string(api.max_exports) + ") and --max-heavy-reads (" + std::to_string(api.max_heavy_reads) +
                         ") would take every request thread; give more threads than their sum (" + std::to_string(heavy) +
                         "), so that /healthz and light reads always have one");
}

int run_serve(const Args& args) {
    std::filesystem::path db = db_path(args);
    http::ServerOptions server;
    server.host = args.get_or("host", "127.0.0.1");
    server.port = static_cast<int>(args.get_int("port", 8080, 0, 65535));
    server.max_body_bytes = static_cast<std::size_t>(args.get_int("max-body", 1 << 20, 1024, 1LL << 30));
    jobs::QueueOptions queue_options;
    queue_options.workers = static_cast<int>(args.get_int("workers", 1, 1, 256));
    jobs::ApiOptions api_options;
    api_options.limits.max_particles = args.get_int("max-particles", 200000, 20, 100000000);
    api_options.limits.allow_sample_files = false;
    queue_options.limits = api_options.limits;
    api_options.max_queued_jobs = args.get_int("max-queued", 1000, 1, 10000000);
    server.threads = static_cast<int>(args.get_int("threads", 16, 1, 1024));
    set_work_slots(args, server.threads, api_options);
    api_options.max_export_bytes = static_cast<std::uint64_t>(args.get_int("max-export-mb", 1024, 1, 1 << 24)) << 20;
    server.max_connections = static_cast<std::size_t>(args.get_int("max-connections", 2048, 16, 1000000));
    server.head_timeout = std::chrono::milliseconds(1000 * args.get_int("head-timeout", 10, 1, 3600));
    server.request_timeout = std::chrono::milliseconds(1000 * args.get_int("request-timeout", 30, 1, 3600));
    queue_options.sweep_interval = std::chrono::milliseconds(1000 * args.get_int("sweep-interval", 10, 1, 86400));
    server.token = token_of(args);
    if (!is_loopback(server.host) && !server.token) {
        if (!args.has("no-token"))
            throw UsageError("--host " + server.host +
                             " is reachable from other machines: give a token (--token-file FILE or $ROCKDEM_TOKEN) "
                             "so that only its holders can submit, cancel or import, or --no-token to allow anyone");
        say("WARNING: listening on " + server.host + " without a token: anyone who reaches this port can submit, "
            "cancel and import");
    }
    std::optional<std::filesystem::path> web;
    if (auto w = args.get("web")) web = *w;
    try {
        server.web_dir = http::find_web_dir(web);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }

    std::signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not end the service
    std::signal(SIGXFSZ, SIG_IGN);  // a file-size limit makes the write fail (reported), not the process die
    sigset_t signals = stop_signals();
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // before any thread starts, so all inherit it

    // Opening read-write migrates the file and settles what a dead process left running.
    {
        auto store = store::Store::open(db);
        report_recovery(store.recovery());
    }
    jobs::JobQueue queue(db, queue_options);
    jobs::Api api(db, &queue, api_options);
    http::HttpServer http(api, server);
    http.bind();
    queue.start();
    say("store " + std::filesystem::absolute(db).string() + ", " + std::to_string(queue_options.workers) + " worker(s)" +
        (server.token ? ", token required for POST" : "") +
        (server.web_dir.empty() ? ", no web page found (use --web DIR)" : ", page from " + server.web_dir.string()));
    say("listening on http://" + server.host + ":" + std::to_string(http.bound_port()));

    std::atomic<bool> served{false};
    std::thread waiter([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        if (served) return;  // woken by the shutdown below, not by an operator
        say(std::string("received ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT") + ", stopping");
        http.stop();
    });
    http.serve();
    // The listener is closed and its requests answered; now the workers settle their jobs.
    served = true;
    pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if no signal came
    waiter.join();
    queue.stop();
    say("stopped");
    return kOk;
}

ROCKDEM_COMMAND(Command{
    "serve",
    "the HTTP service with its job queue and the static page",
    "usage: rockdem serve [--db PATH] [--host 127.0.0.1] [--port 8080] [--workers N] [--token-file FILE]\n"
    "                     [--max-particles N] [--max-body BYTES] [--web DIR] [--threads N]\n"
    "                     [--head-timeout S] [--request-timeout S] [--max-connections N] [--sweep-interval S]\n"
    "                     [--max-queued N] [--max-exports N] [--max-heavy-reads N] [--max-export-mb MB]\n\n"
    "Serves the HTTP API (docs/model.md §15; GET /openapi.json describes it) and the page at /,\n"
    "found beside the executable (../share/rockdem/web) unless --web names it. Jobs are stored in\n"
    "the `jobs` table and run by N worker threads. SIGTERM or SIGINT stop it: a running job writes\n"
    "a checkpoint at its next step and is re-queued, and the next start resumes it from there\n"
    "(its events stay; one stopped while its sample was being prepared fails). A job whose\n"
    "process died (SIGKILL, crash) is re-queued once (by this service's periodic sweep or at its\n"
    "start) and failed after a second death. A host other than loopback needs a token.",
    {{"db", true, "store file (default rockdem.sqlite)"},
     {"host", true, "address to listen on (default 127.0.0.1, loopback only)"},
     {"port", true, "TCP port (default 8080; 0 = any free port, printed on stderr)"},
     {"workers", true, "simulations run at once (default 1)"},
     {"token-file", true, "require Authorization: Bearer <first line of FILE> on POST (default $ROCKDEM_TOKEN)"},
     {"token", true, "the token itself (visible to other users in the process list: prefer --token-file)"},
     {"no-token", false, "allow a non-loopback --host without a token (anyone reaching it may submit)"},
     {"threads", true, "request threads (default 16; slow or idle connections hold none)"},
     {"head-timeout", true, "seconds a client has to send a request's head (default 10)"},
     {"request-timeout", true, "seconds a client has to send a request's body (default 30)"},
     {"max-connections", true, "open connections at once; more are answered 503 (default 2048)"},
     {"sweep-interval", true, "seconds between sweeps for jobs of dead processes and unrecorded ends (default 10)"},
     {"max-particles", true, "largest sample.particles a job may ask for (default 200000)"},
     {"max-body", true, "largest request body in bytes (default 1048576)"},
     {"max-queued", true, "jobs that may wait in the queue; past it POST /jobs and /ensembles get 503 (default 1000)"},
     {"max-exports", true, "ParaView exports (GET /runs/<id>/paraview) at once; more get 503 at once (default threads/8, 2)"},
     {"max-heavy-reads", true, "reads of events, bursts and statistics at once; more get 503 at once (default threads/2, 8); "
                               "with --max-exports fewer than --threads"},
     {"max-export-mb", true, "largest ParaView export's frames in MiB, checked before they are written (default 1024)"},
     {"web", true, "directory of the page (default $ROCKDEM_WEB_DIR, else ../share/rockdem/web beside the executable)"}},
    0,
    run_serve});

}  // namespace
}  // namespace rockdem::cli
