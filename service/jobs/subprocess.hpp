#pragma once
// Running another program (sbatch, squeue, sacct, scontrol) and reading what it printed: no
// shell, so arguments are passed as they are.
#include <string>
#include <vector>

namespace rockdem::jobs {

struct ProgramResult {
    int exit_code = -1;     ///< 127 when the program could not be started; 128 + n when killed by signal n
    std::string out, err;
};

/// Runs argv[0] (looked up in PATH) with argv, stdin from /dev/null, and waits for it.
ProgramResult run_program(const std::vector<std::string>& argv);

}  // namespace rockdem::jobs
