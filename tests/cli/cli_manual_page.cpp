// The manual page rockdem(1) (deploy/rockdem.1.in) against the binary's own help: every
// subcommand that `rockdem --help` lists has a section, every option that `rockdem CMD --help`
// lists is described in that section, and the page names nothing the binary no longer has.
#include <catch2/catch.hpp>

#include "shell_command.hpp"

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace {

std::string help(const std::string& args) {
    auto r = rockdem::test::run_shell(std::string(ROCKDEM_BINARY) + " " + args + " 2>&1");
    REQUIRE(r.code == 0);
    return r.out;
}

/// The names of the `commands:` block of `rockdem --help`.
std::set<std::string> help_commands() {
    std::istringstream in(help("--help"));
    std::set<std::string> names;
    bool inside = false;
    static const std::regex entry(R"(^  ([a-z][a-z-]*)  +\S.*)");
    for (std::string line; std::getline(in, line);) {
        if (line == "commands:") {
            inside = true;
            continue;
        }
        std::smatch m;
        if (inside && std::regex_match(line, m, entry)) names.insert(m[1]);
        else if (inside && line.empty()) break;
    }
    return names;
}

/// The options of the `options:` block of `rockdem CMD --help`.
std::set<std::string> help_options(const std::string& command) {
    std::istringstream in(help(command + " --help"));
    std::set<std::string> names;
    bool inside = false;
    static const std::regex entry(R"(^  --([a-z0-9][a-z0-9-]*)\b.*)");
    for (std::string line; std::getline(in, line);) {
        if (line == "options:") inside = true;
        std::smatch m;
        if (inside && std::regex_match(line, m, entry)) names.insert(m[1]);
    }
    return names;
}

/// Per subcommand section (`.SS "rockdem NAME ...`), the options its `.TP` entries describe
/// (`.B \-\-name` or `.BI \-\-name " VALUE"` on the line after `.TP`); "" holds the page's
/// own OPTIONS section.
std::map<std::string, std::set<std::string>> manual_options() {
    std::ifstream in(std::string(ROCKDEM_SOURCE_DIR) + "/deploy/rockdem.1.in");
    REQUIRE(in);
    std::map<std::string, std::set<std::string>> sections;
    std::string current;
    bool after_tp = false;
    static const std::regex subsection(R"re(^\.SS "rockdem ([a-z][a-z-]*)\b.*)re");
    static const std::regex option(R"(^\.BI? \\-\\-((?:[a-z0-9]|\\-)+).*)");
    for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (std::regex_match(line, m, subsection)) {
            current = m[1];
            sections[current];
        } else if (line.rfind(".SH ", 0) == 0) {
            current.clear();
        } else if (after_tp && std::regex_match(line, m, option)) {
            sections[current].insert(std::regex_replace(m[1].str(), std::regex(R"(\\-)"), "-"));
        }
        after_tp = line == ".TP";
    }
    return sections;
}

/// "a b c", so that a failed comparison shows the names.
std::string joined(const std::set<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
    return out;
}

}  // namespace

TEST_CASE("the manual page has a section for every subcommand of rockdem --help, and no other", "[cli][manual]") {
    auto commands = help_commands();
    REQUIRE(commands.size() >= 9);  // bench bursts collect ensemble export import run serve stats
    auto manual = manual_options();
    std::set<std::string> sections;
    for (const auto& [name, options] : manual)
        if (!name.empty()) sections.insert(name);
    CHECK(joined(sections) == joined(commands));
    CHECK(joined(manual[""]) == "help version");
}

TEST_CASE("the manual page describes every option of each subcommand's --help, and no other", "[cli][manual]") {
    auto manual = manual_options();
    for (const auto& command : help_commands()) {
        INFO("rockdem " << command);
        auto options = help_options(command);
        CHECK_FALSE(options.empty());
        CHECK(joined(manual[command]) == joined(options));
    }
}
