#pragma once
// Runs a shell command line and answers its exit status and standard output: how the CLI tests
// drive the real `rockdem` binary (each test decides where stderr goes in the command line).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace rockdem::test {

struct ShellResult {
    int code;         ///< exit status; -1 when the command did not exit normally
    std::string out;  ///< standard output
};

inline ShellResult run_shell(const std::string& command) {
    FILE* p = popen(command.c_str(), "r");
    REQUIRE(p != nullptr);
    std::string out;
    std::array<char, 4096> buf{};
    while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    const int status = pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace rockdem::test
