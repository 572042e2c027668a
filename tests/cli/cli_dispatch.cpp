// The `rockdem` dispatcher through its real interface: the built binary, its output and exit codes.
#include <catch2/catch.hpp>

#include "shell_command.hpp"

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace {
using Result = rockdem::test::ShellResult;

Result run(const std::string& args) { return rockdem::test::run_shell(std::string(ROCKDEM_BINARY) + " " + args + " 2>&1"); }
}  // namespace

TEST_CASE("rockdem --help lists usage and exits 0", "[cli]") {
    auto r = run("--help");
    CHECK(r.code == 0);
    CHECK(r.out.find("usage: rockdem COMMAND") != std::string::npos);
}

TEST_CASE("rockdem --version prints the project version", "[cli]") {
    auto r = run("--version");
    CHECK(r.code == 0);
    CHECK(r.out.find(std::string("rockdem ") + ROCKDEM_TEST_VERSION) != std::string::npos);
}

TEST_CASE("rockdem without a command or with an unknown one exits 2 with a message", "[cli]") {
    auto none = run("");
    CHECK(none.code == 2);
    auto bad = run("frobnicate");
    CHECK(bad.code == 2);
    CHECK(bad.out.find("unknown command 'frobnicate'") != std::string::npos);
}

TEST_CASE("rockdem run refuses a --stop-exit code that is not 1 or 3-255 with exit 2, naming the option", "[cli]") {
    for (const char* code : {"2", "0", "256", "x"}) {
        INFO("--stop-exit " << code);
        auto r = run(std::string("run no-such-config.json --db /nonexistent-dir/s.sqlite --stop-exit ") + code);
        CHECK(r.code == 2);
        CHECK(r.out.find("--stop-exit") != std::string::npos);
    }
}
