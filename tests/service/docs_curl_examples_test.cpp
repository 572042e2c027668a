// The curl commands that README.md and deploy/README.md show, run as written (only the address
// changed to the test server's) against the real `rockdem serve`: each must answer 2xx.
#include <catch2/catch.hpp>

#include <cstdio>
#include <regex>

#include "serve_child.hpp"

using namespace rockdem;
using namespace std::chrono_literals;

namespace {

/// The curl commands of a Markdown file, continuation lines joined, trailing comments dropped.
std::vector<std::string> curl_commands(const std::filesystem::path& doc) {
    std::vector<std::string> out;
    std::istringstream in(test::read_text(doc));
    std::string line, pending;
    static const std::regex comment(R"(\s+#\s.*$)");
    while (std::getline(in, line)) {
        auto first = line.find_first_not_of(' ');
        if (pending.empty() && (first == std::string::npos || line.compare(first, 5, "curl ") != 0)) continue;
        std::string part = pending.empty() ? line.substr(first) : line;
        bool continues = !part.empty() && part.back() == '\\';
        if (continues) part.pop_back();
        pending += part;
        if (continues) continue;
        out.push_back(std::regex_replace(pending, comment, ""));
        pending.clear();
    }
    return out;
}

/// Runs `command` under /bin/sh with ROCKDEM_TOKEN set; the HTTP status curl saw (0 on failure).
int run_curl(std::string command, int port, const std::string& token) {
    command = std::regex_replace(command, std::regex("localhost:8080"), "127.0.0.1:" + std::to_string(port));
    std::string full = "export ROCKDEM_TOKEN='" + token + "'; " + command + " -o /dev/null -w '%{http_code}'";
    std::FILE* p = ::popen(full.c_str(), "r");
    if (!p) return 0;
    char buf[64] = {};
    std::size_t n = std::fread(buf, 1, sizeof buf - 1, p);
    ::pclose(p);
    return std::atoi(std::string(buf, n).c_str());
}

}  // namespace

TEST_CASE("the curl examples of README.md and deploy/README.md work as written", "[service][process][docs]") {
    test::TempDir dir;
    auto db = dir / "rockdem.sqlite";
    const std::string token = "docs-token";
    test::ServeChild serve(db, dir / "serve.log", {}, {"ROCKDEM_TOKEN=" + token});
    // Run 1 is a finished (imported) catalogue, so the examples that read run 1 have one to read.
    std::string csv = "t,x,y,z,energy\n";
    for (int k = 0; k < 200; ++k) csv += std::to_string(k * 7 % 300) + ",0.1,0.2,0.3," + std::to_string(1 + k % 5) + "\n";
    auto res = serve.client().Post("/runs/import?tc=5", {{"Authorization", "Bearer " + token}}, csv, "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 201);

    std::vector<std::string> commands;
    for (const char* doc : {"deploy/README.md", "README.md"})
        for (auto& c : curl_commands(std::filesystem::path(ROCKDEM_SOURCE_DIR) / doc)) commands.push_back(c);
    REQUIRE(commands.size() >= 6);
    for (const auto& c : commands) {
        INFO(c);
        int status = run_curl(c, serve.port(), token);
        CHECK(status >= 200);
        CHECK(status < 300);
    }
    // The examples queue a job and cancel it: it must end cancelled, not run on.
    auto jobs = serve.get("/jobs");
    REQUIRE(jobs["total"] == 1);
    auto job = serve.wait_for_final(jobs["jobs"][0]["id"].get<int64_t>(), 60s);
    CHECK(job["state"] == "cancelled");
}
