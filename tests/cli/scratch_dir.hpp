#pragma once
// A temporary working directory in which the CLI tests run the real `rockdem` binary, with its
// exit status, standard output and standard error; removed with everything in it.
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "shell_command.hpp"

namespace rockdem::test {

struct CliResult {
    int code;
    std::string out;   ///< stdout
    std::string err;   ///< stderr
};

class ScratchDir {
public:
    ScratchDir() {
        std::string tmpl = (std::filesystem::temp_directory_path() / "rockdem-cli-XXXXXX").string();
        REQUIRE(mkdtemp(tmpl.data()) != nullptr);
        dir_ = tmpl;
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(dir_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    std::string operator/(const std::string& name) const { return (dir_ / name).string(); }
    /// `rockdem ARGS` run in this directory.
    CliResult run(const std::string& args) const {
        const std::string err_file = *this / "stderr.txt";
        const auto r = run_shell("cd '" + dir_.string() + "' && " + ROCKDEM_BINARY + " " + args + " 2>'" + err_file + "'");
        std::ifstream e(err_file);
        return {r.code, r.out, std::string((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>())};
    }

private:
    std::filesystem::path dir_;
};

}  // namespace rockdem::test
