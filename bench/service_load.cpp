// bench_service_load: `rockdem serve` under many concurrent readers while a small job runs.
// Starts the real binary on a loopback port with a fresh store, runs the job once to prepare its
// sample and once alone (the baseline), then runs it again while R reader threads fetch the API's
// read routes for D seconds, once with keep-alive connections and once with a new connection
// per request. Prints per mode: requests served, errors (transport failures and non-200
// answers), p50/p99/max latency, and the job's wall time against the baseline (its slowdown).
// Then the heavy mode: H clients ask at once for the heaviest answers (the ParaView tar with a
// frame per break, every event, the burst catalogue in CSV, the statistics) of an imported
// catalogue of E events and of the finished run, while light readers fetch /healthz and small
// answers; prints the server's resident memory idle and at its peak (VmHWM), the p99 of
// /healthz and of the light reads, and every answer that is neither 200 nor the budget's 503/429.
// usage: bench_service_load [--readers 200] [--seconds 20] [--particles 300]
//                           [--strain-rate 1e-6] [--heavy 16] [--events 200000]
//                           [--binary build/service/rockdem]
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

struct Options {
    int readers = 200;
    int seconds = 20;
    int particles = 300;
    int heavy = 16;
    int events = 200000;
    std::string strain_rate = "1e-6";
    fs::path binary;
};

Options parse(int argc, char** argv) {
    Options o;
    o.binary = fs::read_symlink("/proc/self/exe").parent_path() / "service" / "rockdem";
    for (int k = 1; k + 1 < argc; k += 2) {
        std::string a = argv[k];
        if (a == "--readers") o.readers = std::atoi(argv[k + 1]);
        else if (a == "--seconds") o.seconds = std::atoi(argv[k + 1]);
        else if (a == "--particles") o.particles = std::atoi(argv[k + 1]);
        else if (a == "--strain-rate") o.strain_rate = argv[k + 1];
        else if (a == "--binary") o.binary = argv[k + 1];
        else if (a == "--heavy") o.heavy = std::atoi(argv[k + 1]);
        else if (a == "--events") o.events = std::atoi(argv[k + 1]);
        else {
            std::fprintf(stderr, "bench_service_load: unknown option %s\n", a.c_str());
            std::exit(2);
        }
    }
    return o;
}

/// A port that was free a moment ago (the kernel's choice for port 0).
int free_port() {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    close(fd);
    return ntohs(a.sin_port);
}

struct Child {
    pid_t pid = -1;
    ~Child() {
        if (pid > 0) {
            kill(pid, SIGTERM);
            waitpid(pid, nullptr, 0);
        }
    }
};

nlohmann::json get(int port, const std::string& path) {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30s);
    auto r = c.Get(path.c_str());
    if (!r) throw std::runtime_error("GET " + path + " failed");
    return nlohmann::json::parse(r->body);
}

/// Submits the job and waits for it to end; returns {job id, run id, wall seconds}.
struct JobTime {
    int64_t job = 0, run = 0;
    double seconds = 0;
};

JobTime run_job(int port, const std::string& config) {
    httplib::Client c("127.0.0.1", port);
    auto t0 = Clock::now();
    auto r = c.Post("/jobs", config, "application/json");
    if (!r || r->status != 202) throw std::runtime_error("POST /jobs failed");
    auto a = nlohmann::json::parse(r->body);
    JobTime out{a["id"].get<int64_t>(), a["run_id"].get<int64_t>(), 0};
    while (true) {
        auto j = get(port, "/jobs/" + std::to_string(out.job));
        std::string s = j["state"];
        if (s != "queued" && s != "running") {
            if (s != "succeeded") throw std::runtime_error("the job ended " + s);
            break;
        }
        std::this_thread::sleep_for(50ms);
    }
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
}

struct Load {
    std::vector<double> latencies_ms;
    int64_t errors = 0;
};

Load readers(int port, int count, int seconds, bool keep_alive, const std::vector<std::string>& paths) {
    std::vector<Load> per(static_cast<std::size_t>(count));
    std::vector<std::thread> threads;
    auto end = Clock::now() + std::chrono::seconds(seconds);
    for (int t = 0; t < count; ++t) {
        threads.emplace_back([&, t] {
            auto& mine = per[static_cast<std::size_t>(t)];
            std::size_t k = static_cast<std::size_t>(t);
            std::unique_ptr<httplib::Client> shared;
            while (Clock::now() < end) {
                if (!keep_alive || !shared) {
                    shared = std::make_unique<httplib::Client>("127.0.0.1", port);
                    shared->set_keep_alive(keep_alive);
                    shared->set_connection_timeout(10s);
                    shared->set_read_timeout(30s);
                }
                const auto& path = paths[k++ % paths.size()];
                auto t0 = Clock::now();
                auto r = shared->Get(path.c_str());
                double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
                if (!r || r->status != 200) {
                    ++mine.errors;
                    shared.reset();
                } else {
                    mine.latencies_ms.push_back(ms);
                }
            }
        });
    }
    for (auto& th : threads) th.join();
    Load all;
    for (auto& p : per) {
        all.errors += p.errors;
        all.latencies_ms.insert(all.latencies_ms.end(), p.latencies_ms.begin(), p.latencies_ms.end());
    }
    std::sort(all.latencies_ms.begin(), all.latencies_ms.end());
    return all;
}

/// A field of /proc/<pid>/status in kB (VmRSS, VmHWM), or -1.
long status_kb(pid_t pid, const char* field) {
    FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
    if (!f) return -1;
    char line[256];
    long kb = -1;
    const std::string key = std::string(field) + ":";
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, key.c_str(), key.size()) == 0) kb = std::atol(line + key.size());
    std::fclose(f);
    return kb;
}

/// A catalogue of n events (t, x, y, z, energy) with bursts of all sizes, as CSV.
std::string synthetic_catalogue(int n) {
    std::mt19937_64 rng(7);
    std::exponential_distribution<double> gap(1.0);
    std::uniform_real_distribution<double> u(0, 100);
    std::string csv = "t,x,y,z,energy\n";
    double t = 0;
    for (int k = 0; k < n; ++k) {
        t += gap(rng) < 0.7 ? 0.5 : 5.0 + gap(rng);  // most breaks close together: bursts
        csv += std::to_string(t) + "," + std::to_string(u(rng)) + "," + std::to_string(u(rng)) + "," +
               std::to_string(u(rng)) + "," + std::to_string(1e-6 * (1 + gap(rng))) + "\n";
    }
    return csv;
}

struct Heavy {
    Load healthz, light;
    int64_t served = 0, refused = 0, other = 0;  ///< heavy answers: 200, 503/429, anything else
};

Heavy heavy_mode(int port, int heavy, int light, int seconds, const std::vector<std::string>& heavy_paths,
                 const std::vector<std::string>& light_paths) {
    Heavy out;
    std::atomic<int64_t> served{0}, refused{0}, other{0};
    auto end = Clock::now() + std::chrono::seconds(seconds);
    std::vector<std::thread> threads;
    for (int t = 0; t < heavy; ++t)
        threads.emplace_back([&, t] {
            std::size_t k = static_cast<std::size_t>(t);
            while (Clock::now() < end) {
                httplib::Client c("127.0.0.1", port);
                c.set_read_timeout(120s);
                auto r = c.Get(heavy_paths[k++ % heavy_paths.size()].c_str());
                if (r && r->status == 200) ++served;
                else if (r && (r->status == 503 || r->status == 429)) ++refused;
                else ++other;
            }
        });
    std::thread health([&] { out.healthz = readers(port, 1, seconds, true, {"/healthz"}); });
    out.light = readers(port, light, seconds, true, light_paths);
    health.join();
    for (auto& th : threads) th.join();
    out.served = served;
    out.refused = refused;
    out.other = other;
    return out;
}

/// The first three fields of /proc/loadavg ("3.10 2.95 2.80"): the machine's load, printed
/// beside the figures, which depend on it.
std::string load_average() {
    FILE* f = std::fopen("/proc/loadavg", "r");
    if (!f) return "?";
    char text[64] = {};
    double a = 0, b = 0, c = 0;
    const bool ok = std::fscanf(f, "%lf %lf %lf", &a, &b, &c) == 3;
    std::fclose(f);
    if (!ok) return "?";
    std::snprintf(text, sizeof text, "%.2f %.2f %.2f", a, b, c);
    return text;
}

double quantile(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) return 0;
    return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
}

}  // namespace

int main(int argc, char** argv) {
    Options o = parse(argc, argv);
    std::signal(SIGPIPE, SIG_IGN);
    std::random_device rd;
    fs::path dir = fs::temp_directory_path() / ("rockdem-bench-load-" + std::to_string(rd()));
    fs::create_directories(dir);
    const int port = free_port();
    Child serve;
    serve.pid = fork();
    if (serve.pid == 0) {
        std::string p = std::to_string(port), db = (dir / "rockdem.sqlite").string(), log = (dir / "serve.log").string();
        std::freopen(log.c_str(), "w", stderr);
        // A body large enough for the heavy mode's imported catalogue.
        execl(o.binary.c_str(), o.binary.c_str(), "serve", "--db", db.c_str(), "--port", p.c_str(), "--workers", "1",
              "--max-body", "67108864", static_cast<char*>(nullptr));
        _exit(127);
    }
    for (int k = 0;; ++k) {
        httplib::Client c("127.0.0.1", port);
        if (auto r = c.Get("/healthz"); r && r->status == 200) break;
        if (k == 300 || waitpid(serve.pid, nullptr, WNOHANG) != 0) {
            std::fprintf(stderr, "bench_service_load: rockdem serve did not start (%s)\n", o.binary.c_str());
            return 1;
        }
        std::this_thread::sleep_for(100ms);
    }
    const std::string config = R"({"seed":1,"sample":{"particles":)" + std::to_string(o.particles) +
                               R"(},"loading":{"strain_rate_per_step":)" + o.strain_rate + R"(},"analysis":{"tc":25}})";
    auto first = run_job(port, config);  // prepares and stores the sample
    auto alone = run_job(port, config);  // the baseline: sample reused, no readers
    std::printf("rockdem serve under load: %d readers, %d s per mode, job N=%d strain rate %s\n", o.readers, o.seconds,
                o.particles, o.strain_rate.c_str());
    std::printf("job alone: %.2f s (run %lld; first run with preparation %.2f s)\n", alone.seconds,
                static_cast<long long>(alone.run), first.seconds);
    std::printf("| mode | requests | errors | req/s | p50 ms | p99 ms | max ms | job s | slowdown |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (bool keep_alive : {true, false}) {
        JobTime loaded;
        std::thread job([&] { loaded = run_job(port, config); });
        std::this_thread::sleep_for(200ms);  // the job is queued and claimed
        auto running = get(port, "/jobs?limit=1")["jobs"][0];
        std::string job_id = std::to_string(running["id"].get<int64_t>());
        std::string run_id = std::to_string(running["run_id"].get<int64_t>());
        std::string done = std::to_string(alone.run);
        std::vector<std::string> paths = {"/healthz",
                                          "/jobs/" + job_id,
                                          "/runs?limit=20",
                                          "/runs/" + done,
                                          "/runs/" + done + "/bursts?limit=50",
                                          "/runs/" + done + "/curve",
                                          "/runs/" + run_id + "/events?limit=100",
                                          "/jobs?limit=20"};
        auto load = readers(port, o.readers, o.seconds, keep_alive, paths);
        job.join();
        double served = static_cast<double>(load.latencies_ms.size());
        std::printf("| %s | %zu | %lld | %.0f | %.1f | %.1f | %.1f | %.2f | %.2fx |\n",
                    keep_alive ? "keep-alive" : "new connection each", load.latencies_ms.size(),
                    static_cast<long long>(load.errors), served / o.seconds, quantile(load.latencies_ms, 0.5),
                    quantile(load.latencies_ms, 0.99), load.latencies_ms.empty() ? 0.0 : load.latencies_ms.back(),
                    loaded.seconds, loaded.seconds / alone.seconds);
        std::fflush(stdout);
    }
    if (o.heavy > 0) {
        httplib::Client c("127.0.0.1", port);
        c.set_read_timeout(300s);
        auto imported = c.Post("/runs/import?tc=1", synthetic_catalogue(o.events), "text/csv");
        if (!imported || imported->status != 201)
            throw std::runtime_error("POST /runs/import failed" +
                                     (imported ? ": " + std::to_string(imported->status) + " " + imported->body : std::string()));
        const std::string cat = std::to_string(nlohmann::json::parse(imported->body)["id"].get<int64_t>());
        const std::string done = std::to_string(alone.run);
        const int64_t breaks = get(port, "/runs/" + done)["break_events"].get<int64_t>();
        const long idle = status_kb(serve.pid, "VmRSS");
        const std::vector<std::string> heavy_paths = {
            "/runs/" + done + "/paraview?frames=" + std::to_string(std::max<int64_t>(1, breaks)),
            "/runs/" + cat + "/events?limit=100000", "/runs/" + cat + "/bursts?format=csv",
            "/runs/" + cat + "/stats", "/runs/" + cat + "/bursts"};
        const std::vector<std::string> light_paths = {"/runs/" + done, "/runs?limit=20", "/jobs?limit=20",
                                                      "/runs/" + done + "/curve"};
        const std::string load_before = load_average();
        auto h = heavy_mode(port, o.heavy, 4, o.seconds, heavy_paths, light_paths);
        const long peak = status_kb(serve.pid, "VmHWM");
        const std::string load_after = load_average();
        std::printf("\nheavy mode: %d clients asking for the heaviest answers (%d imported events; the run's %lld breaks "
                    "as ParaView frames), 4 light readers and one /healthz reader, %d s\n",
                    o.heavy, o.events, static_cast<long long>(breaks), o.seconds);
        std::printf("load average (1, 5, 15 min) before: %s, after: %s\n", load_before.c_str(), load_after.c_str());
        std::printf("| heavy answers 200 | 503/429 | other | RSS idle MB | RSS peak MB | /healthz p99 ms | light p99 ms | light errors |\n");
        std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
        std::printf("| %lld | %lld | %lld | %.1f | %.1f | %.1f | %.1f | %lld |\n", static_cast<long long>(h.served),
                    static_cast<long long>(h.refused), static_cast<long long>(h.other), idle / 1024.0, peak / 1024.0,
                    quantile(h.healthz.latencies_ms, 0.99), quantile(h.light.latencies_ms, 0.99),
                    static_cast<long long>(h.light.errors + h.healthz.errors));
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    return 0;
}
