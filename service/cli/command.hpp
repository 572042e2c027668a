#pragma once
// The `rockdem` subcommand registry. Each subcommand lives in its own cmd_*.cpp and registers
// itself with a static ROCKDEM_COMMAND; main.cpp only dispatches.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "args.hpp"

namespace rockdem::cli {

/// The documented exit codes (docs/model.md §14): 0 success, 1 runtime failure, 2 bad usage or invalid input.
/// kStoppedBeforeCheckpoint (EX_TEMPFAIL) is not one of them: an ensemble task runs
/// `rockdem run --stop-exit 75`, so that a stop request that ended the run before anything
/// resumable was stored tells its check "run it again" rather than "failed".
enum ExitCode { kOk = 0, kRuntimeFailure = 1, kUsage = 2, kStoppedBeforeCheckpoint = 75 };

/// Thrown for bad usage or invalid input; main prints it and exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Command {
    std::string name;
    std::string summary;                    ///< one line for `rockdem --help`
    std::string usage;                      ///< full text for `rockdem NAME --help`
    std::vector<OptionSpec> options;        ///< accepted --options
    int max_positionals = 0;
    std::function<int(const Args&)> run;    ///< returns the exit code
};

std::vector<Command>& registry();
bool register_command(Command c);

}  // namespace rockdem::cli

#define ROCKDEM_CONCAT_INNER(a, b) a##b
#define ROCKDEM_CONCAT(a, b) ROCKDEM_CONCAT_INNER(a, b)
#define ROCKDEM_COMMAND(...) \
    static const bool ROCKDEM_CONCAT(rockdem_registered_, __LINE__) = ::rockdem::cli::register_command(__VA_ARGS__)
