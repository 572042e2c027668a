#pragma once
// The real `rockdem serve` binary as a child process with any arguments and environment, and
// raw-socket clients for requests httplib's client would not send (bytes that are not UTF-8,
// heads sent line by line, bodies that never come).
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "service_fixture.hpp"

namespace rockdem::test {

/// A port that was free a moment ago (the kernel's choice for port 0).
inline int free_port() {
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

/// The binary under test: this build's, or $ROCKDEM_TEST_BINARY (to run these tests against
/// another build, e.g. to see which of them an older one fails).
inline std::string serve_binary() {
    const char* other = std::getenv("ROCKDEM_TEST_BINARY");
    return other && *other ? other : ROCKDEM_BINARY;
}

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class ServeChild {
public:
    /// Starts `rockdem serve --db DB --port PORT ARGS...` with `env` added ("NAME=value"); its
    /// stdout and stderr go to `log`. With `wait_healthy`, waits until GET /healthz answers.
    ServeChild(const std::filesystem::path& db, const std::filesystem::path& log, std::vector<std::string> args = {},
               std::vector<std::string> env = {}, bool wait_healthy = true, std::string host = "127.0.0.1")
        : port_(free_port()), log_(log) {
        const std::string binary = serve_binary();
        std::vector<std::string> argv = {binary, "serve", "--db", db.string(), "--port", std::to_string(port_),
                                         "--host", host};
        argv.insert(argv.end(), args.begin(), args.end());
        pid_ = fork();
        if (pid_ == 0) {
            int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            for (auto& e : env) putenv(e.data());
            std::vector<char*> cargv;
            for (auto& a : argv) cargv.push_back(a.data());
            cargv.push_back(nullptr);
            execv(binary.c_str(), cargv.data());
            _exit(127);
        }
        if (!wait_healthy) return;
        bool up = wait_until([&] {
            auto res = client().Get("/healthz");
            return (res && res->status == 200) || !alive();
        }, std::chrono::seconds(30));
        if (!up || !alive()) throw std::runtime_error("rockdem serve did not start: " + read_text(log_));
    }
    ~ServeChild() {
        if (pid_ > 0) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    ServeChild(const ServeChild&) = delete;
    ServeChild& operator=(const ServeChild&) = delete;

    int port() const { return port_; }
    pid_t pid() const { return pid_; }
    std::string log() const { return read_text(log_); }

    /// True while the process runs (reaps it when it has ended).
    bool alive() {
        if (pid_ <= 0) return false;
        int status = 0;
        pid_t r = waitpid(pid_, &status, WNOHANG);
        if (r == 0) return true;
        exit_status_ = status;
        pid_ = -1;
        return false;
    }
    /// Waits up to `timeout` for the process to end; its wait status, or -1 if it still runs.
    int wait_exit(std::chrono::milliseconds timeout) {
        wait_until([&] { return !alive(); }, timeout);
        return pid_ > 0 ? -1 : exit_status_;
    }
    int kill_and_wait(int sig) {
        if (pid_ <= 0) return exit_status_;
        kill(pid_, sig);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return status;
    }

    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port_);
        c.set_connection_timeout(std::chrono::seconds(2));
        c.set_read_timeout(std::chrono::seconds(10));
        return c;
    }
    nlohmann::json get(const std::string& path) const {
        auto res = client().Get(path.c_str());
        if (!res) throw std::runtime_error("GET " + path + ": " + httplib::to_string(res.error()));
        return nlohmann::json::parse(res->body);
    }

    /// Polls GET /jobs/<id> until the job is in a final state or `timeout` passes.
    nlohmann::json wait_for_final(int64_t job, std::chrono::milliseconds timeout) const {
        nlohmann::json j;
        wait_until([&] {
            j = get("/jobs/" + std::to_string(job));
            std::string s = j.value("state", "");
            return s == "succeeded" || s == "failed" || s == "cancelled";
        }, timeout);
        return j;
    }

private:
    int port_;
    std::filesystem::path log_;
    pid_t pid_ = -1;
    int exit_status_ = 0;
};

/// A raw TCP connection to 127.0.0.1:port.
class RawConnection {
public:
    explicit RawConnection(int port) {
        fd_ = socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<uint16_t>(port));
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            close(fd_);
            fd_ = -1;
        }
        int one = 1;
        if (fd_ >= 0) setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    }
    ~RawConnection() {
        if (fd_ >= 0) close(fd_);
    }
    RawConnection(const RawConnection&) = delete;
    RawConnection& operator=(const RawConnection&) = delete;
    RawConnection(RawConnection&& o) noexcept : fd_(o.fd_), closed_(o.closed_) { o.fd_ = -1; }

    bool ok() const { return fd_ >= 0; }
    int fd() const { return fd_; }
    /// Sends all of `bytes`; false when the peer is gone.
    bool send_all(const std::string& bytes) {
        std::size_t done = 0;
        while (done < bytes.size()) {
            ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
            if (n <= 0) return false;
            done += static_cast<std::size_t>(n);
        }
        return true;
    }
    /// True when bytes (or EOF) can be read within `timeout`.
    bool readable(std::chrono::milliseconds timeout) const {
        pollfd p{fd_, POLLIN, 0};
        return ::poll(&p, 1, static_cast<int>(timeout.count())) > 0;
    }
    /// Reads until EOF, a complete response (by Content-Length), or `timeout`.
    std::string read_response(std::chrono::milliseconds timeout) {
        std::string in;
        auto end = std::chrono::steady_clock::now() + timeout;
        char buf[16384];
        while (std::chrono::steady_clock::now() < end) {
            auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
            if (!readable(std::max(left, std::chrono::milliseconds(1)))) break;
            ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
            if (n <= 0) {
                closed_ = true;  // EOF or reset: the server closed the connection
                break;
            }
            in.append(buf, static_cast<std::size_t>(n));
            if (complete(in)) break;
        }
        return in;
    }

    /// True once a read found the connection closed by the server.
    bool closed() const { return closed_; }

private:
    static bool complete(const std::string& in) {
        auto head_end = in.find("\r\n\r\n");
        if (head_end == std::string::npos) return false;
        if (in.compare(0, 12, "HTTP/1.1 100") == 0) return complete(in.substr(head_end + 4));
        auto cl = in.find("Content-Length: ");
        if (cl == std::string::npos || cl > head_end) return true;
        auto n = std::stoul(in.substr(cl + 16));
        return in.size() >= head_end + 4 + n;
    }
    int fd_ = -1;
    bool closed_ = false;
};

/// The status code of a raw response ("HTTP/1.1 400 ..." → 400; 0 when there is none).
inline int status_of(const std::string& response) {
    if (response.size() < 12 || response.compare(0, 5, "HTTP/") != 0) return 0;
    return std::atoi(response.c_str() + 9);
}
inline std::string body_of(const std::string& response) {
    auto k = response.find("\r\n\r\n");
    return k == std::string::npos ? std::string() : response.substr(k + 4);
}
inline std::string header_of(const std::string& response, const std::string& name) {
    auto head = response.substr(0, response.find("\r\n\r\n"));
    auto k = head.find("\r\n" + name + ": ");
    if (k == std::string::npos) return {};
    auto start = k + 4 + name.size();
    return head.substr(start, head.find("\r\n", start) - start);
}

/// One request on a new connection; the raw response.
inline std::string exchange(int port, const std::string& request,
                            std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    RawConnection c(port);
    if (!c.ok() || !c.send_all(request)) return {};
    return c.read_response(timeout);
}

/// Submits `config` and returns the job id (fails the test otherwise).
inline int64_t submit_job(const ServeChild& s, const std::string& config, const httplib::Headers& headers = {}) {
    auto res = s.client().Post("/jobs", headers, config, "application/json");
    if (!res || res->status != 202)
        throw std::runtime_error("POST /jobs: " + (res ? std::to_string(res->status) + " " + res->body : std::string("no answer")));
    return nlohmann::json::parse(res->body)["id"].get<int64_t>();
}

inline bool job_loading(const ServeChild& s, int64_t job) {
    auto j = s.get("/jobs/" + std::to_string(job));
    return j["state"] == "running" && j["progress"]["phase"] == "loading";
}

}  // namespace rockdem::test
