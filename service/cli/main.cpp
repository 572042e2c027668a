// `rockdem`: one binary, subcommands as docs/model.md lists them. main only dispatches;
// each subcommand is a cmd_*.cpp that registers itself.
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <unistd.h>

#include "command.hpp"
#include "rockdem/version.hpp"

namespace rockdem::cli {

std::vector<Command>& registry() {
    static std::vector<Command> commands;
    return commands;
}

bool register_command(Command c) {
    registry().push_back(std::move(c));
    return true;
}

namespace {

void print_help(std::ostream& os) {
    auto commands = registry();
    std::sort(commands.begin(), commands.end(), [](auto& a, auto& b) { return a.name < b.name; });
    os << "rockdem " << version() << " — bonded-particle DEM of a porous rock under uniaxial compression\n\n"
       << "usage: rockdem COMMAND [OPTIONS]\n       rockdem --help | --version\n\ncommands:\n";
    for (const auto& c : commands) {
        os << "  " << c.name;
        // Names up to 8 characters line up; a longer one keeps two spaces before its summary.
        for (std::size_t k = c.name.size(); k < std::max<std::size_t>(10, c.name.size() + 2); ++k) os << ' ';
        os << c.summary << "\n";
    }
    os << "\n`rockdem COMMAND --help` describes a command. Exit codes: 0 success, 1 runtime failure,\n"
       << "2 bad usage or invalid input.\n";
}

void print_command_help(const Command& c, std::ostream& os) {
    os << c.usage << "\n";
    if (!c.options.empty()) {
        os << "\noptions:\n";
        for (const auto& o : c.options) {
            std::string left = "  --" + o.name + (o.takes_value ? " VALUE" : "");
            os << left;
            for (std::size_t k = left.size(); k < 24; ++k) os << ' ';
            os << " " << o.help << "\n";
        }
    }
}

}  // namespace
}  // namespace rockdem::cli

namespace {
// libgomp's default spin-waiting at barriers makes two engine threads far slower than one
// when a core is shared with anything else (measured: 0.06–0.2 M particle-steps/s instead of
// 1.3–1.6 M). libgomp reads OMP_WAIT_POLICY once, when it is loaded, so the binary sets it
// and re-executes itself; an explicit setting by the user is kept.
void ensure_passive_omp_wait(char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
    setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then run with the default policy
}
}  // namespace

int main(int argc, char** argv) {
    using namespace rockdem::cli;
    ensure_passive_omp_wait(argv);
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        print_help(std::cerr);
        return kUsage;
    }
    const std::string& name = args[0];
    if (name == "help" && args.size() > 1) {  // `rockdem help CMD` = `rockdem CMD --help`
        for (const auto& c : registry())
            if (c.name == args[1]) {
                print_command_help(c, std::cout);
                return kOk;
            }
        std::cerr << "rockdem help: unknown command '" << args[1] << "' (see rockdem --help)\n";
        return kUsage;
    }
    if (name == "--help" || name == "-h" || name == "help") {
        print_help(std::cout);
        return kOk;
    }
    if (name == "--version") {
        std::cout << "rockdem " << rockdem::version() << " (commit " << rockdem::git_commit() << ")\n"
                  << "built with " << rockdem::build_flags() << "\n";
        return kOk;
    }
    const Command* cmd = nullptr;
    for (const auto& c : registry())
        if (c.name == name) cmd = &c;
    if (!cmd) {
        std::cerr << "rockdem: unknown command '" << name << "' (see rockdem --help)\n";
        return kUsage;
    }
    std::vector<std::string> rest(args.begin() + 1, args.end());
    if (std::find(rest.begin(), rest.end(), "--help") != rest.end() ||
        std::find(rest.begin(), rest.end(), "-h") != rest.end()) {
        print_command_help(*cmd, std::cout);
        return kOk;
    }
    try {
        Args parsed = Args::parse(rest, cmd->options, cmd->max_positionals);
        return cmd->run(parsed);
    } catch (const UsageError& e) {
        std::cerr << "rockdem " << name << ": " << e.what() << "\n";
        return kUsage;
    } catch (const std::exception& e) {
        std::cerr << "rockdem " << name << ": error: " << e.what() << "\n";
        return kRuntimeFailure;
    }
}
