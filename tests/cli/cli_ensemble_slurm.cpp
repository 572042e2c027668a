// `rockdem ensemble --executor slurm` and `rockdem ensemble status` through the built binary,
// with the Slurm commands (sbatch, squeue, sacct, scontrol) replaced by scripts first on PATH
// that record their arguments and print what the real commands print for those arguments
// (sbatch --parsable: the job id; squeue -h -o %i|%T|%r; sacct -n -P -X -o JobID,State,ExitCode;
// scontrol show job -o: one line of Key=Value words per task). The real cluster is
// tests/slurm/ensemble_on_slurm.sh; these cover what one cluster cannot show: the options a
// site needs, the command line beating the configuration, and states read from sacct.
#include <catch2/catch.hpp>

#include "shell_command.hpp"

#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Dir {
    fs::path path;
    Dir() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("rockdem-cli-slurm-" + std::to_string(rd()));
        fs::create_directories(path / "bin");
    }
    ~Dir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

std::string read_text(const fs::path& p) {
    std::ifstream f(p);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// A stand-in for a Slurm command: appends its arguments, one per line, to NAME.args and prints `out`.
void stub(const Dir& dir, const std::string& name, const std::string& out, int code = 0) {
    const fs::path script = dir.path / "bin" / name;
    const fs::path out_file = dir.path / "bin" / (name + ".out");
    write(out_file, out);
    write(script, "#!/bin/sh\nprintf '%s\\n' \"$@\" >> '" + (dir.path / (name + ".args")).string() + "'\ncat '" +
                      out_file.string() + "'\nexit " + std::to_string(code) + "\n");
    chmod(script.c_str(), 0755);
}

std::vector<std::string> recorded_args(const Dir& dir, const std::string& name) {
    std::istringstream in(read_text(dir.path / (name + ".args")));
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

using Result = rockdem::test::ShellResult;

/// The binary with the stubs first on PATH; stdout only (stderr to stderr.txt).
Result run(const std::string& args, const Dir& dir) {
    return rockdem::test::run_shell("cd '" + dir.path.string() + "' && PATH='" + (dir.path / "bin").string() +
                                    "':\"$PATH\" " + std::string(ROCKDEM_BINARY) + " " + args + " 2>stderr.txt");
}

std::string stderr_of(const Dir& dir) { return read_text(dir.path / "stderr.txt"); }

}  // namespace

TEST_CASE("rockdem ensemble --executor slurm passes the configuration's slurm options to sbatch, the command line's winning",
          "[cli][ensemble][slurm]") {
    Dir dir;
    stub(dir, "sbatch", "4242\n");
    write(dir.path / "c.json", R"({"sample": {"particles": 300}, "threads": 1,
        "slurm": {"partition": "short", "account": "rock-lab", "time": "01:00:00", "qos": "normal", "mem": "2G",
                  "cpus_per_task": 2, "sbatch_args": ["--comment=from-config"], "signal_seconds": 45}})");
    auto made = run("ensemble c.json --seeds 1-2 --executor slurm --db e.sqlite --work-dir ens --partition long "
                    "--time 00:10:00 --cpus-per-task 4 --sbatch-args '--comment=from-cli --nice=5'",
                    dir);
    INFO(stderr_of(dir));
    REQUIRE(made.code == 0);
    CHECK(made.out == "1\n");
    const std::string script = fs::absolute(dir.path / "ens" / "ensemble.sbatch").lexically_normal().string();
    // The configuration's flags before the command line's: sbatch takes the last of a repeated flag.
    CHECK(recorded_args(dir, "sbatch") ==
          std::vector<std::string>{"--parsable", "--partition=long", "--account=rock-lab", "--time=00:10:00", "--qos=normal",
                                   "--mem=2G", "--cpus-per-task=4", "--comment=from-config", "--comment=from-cli",
                                   "--nice=5", script});
    CHECK(read_text(script).find("#SBATCH --signal=TERM@45\n") != std::string::npos);
    CHECK(read_text(script).find("#SBATCH --array=0-1\n") != std::string::npos);

    auto shown = nlohmann::json::parse(run("ensemble show 1 --db e.sqlite", dir).out);
    CHECK(shown["slurm_job_id"] == "4242");
    CHECK(shown["slurm"]["partition"] == "long");
    CHECK(shown["slurm"]["account"] == "rock-lab");
    CHECK(shown["slurm"]["cpus_per_task"] == 4);
    CHECK(shown["members"][1]["slurm_task"] == "4242_1");
    CHECK(shown["members"][1]["state"] == "submitted");
}

TEST_CASE("rockdem ensemble --executor slurm refuses a wrong slurm value with exit 2 naming the field, calling no sbatch",
          "[cli][ensemble][slurm]") {
    Dir dir;
    stub(dir, "sbatch", "4242\n");
    write(dir.path / "zero.json", R"({"sample": {"particles": 300}, "slurm": {"cpus_per_task": 0}})");
    write(dir.path / "text.json", R"({"sample": {"particles": 300}, "slurm": {"cpus_per_task": "4", "time": 30}})");
    write(dir.path / "ok.json", R"({"sample": {"particles": 300}})");

    CHECK(run("ensemble zero.json --seeds 1-2 --executor slurm --db e.sqlite --work-dir ens", dir).code == 2);
    CHECK(stderr_of(dir).find("slurm.cpus_per_task: must be an integer from 1 to 1024") != std::string::npos);
    CHECK(run("ensemble text.json --seeds 1-2 --executor slurm --db e.sqlite --work-dir ens", dir).code == 2);
    CHECK(stderr_of(dir).find("slurm.cpus_per_task: must be an integer") != std::string::npos);
    CHECK(stderr_of(dir).find("slurm.time: must be a non-empty text") != std::string::npos);
    CHECK(run("ensemble ok.json --seeds 1-2 --executor slurm --db e.sqlite --work-dir ens --cpus-per-task 0", dir).code == 2);
    CHECK(stderr_of(dir).find("slurm.cpus_per_task (--cpus-per-task): must be an integer from 1 to 1024") != std::string::npos);
    CHECK(run("ensemble ok.json --seeds 1-2 --executor slurm --db e.sqlite --work-dir ens --partition ''", dir).code == 2);
    CHECK(stderr_of(dir).find("slurm.partition (--partition): must be a non-empty text") != std::string::npos);

    CHECK_FALSE(fs::exists(dir.path / "sbatch.args"));
    CHECK_FALSE(fs::exists(dir.path / "e.sqlite"));
    CHECK_FALSE(fs::exists(dir.path / "ens" / "ensemble.json"));
}

TEST_CASE("rockdem ensemble status reads the tasks squeue no longer lists from sacct, and restarts from scontrol",
          "[cli][ensemble][slurm]") {
    Dir dir;
    stub(dir, "sbatch", "123\n");
    write(dir.path / "c.json", R"({"sample": {"particles": 300}})");
    REQUIRE(run("ensemble c.json --seeds 1-4 --executor slurm --db e.sqlite --work-dir ens", dir).code == 0);

    // The array has left the queue (squeue lists nothing); accounting knows tasks 1-3 (task 3
    // still pending, so listed as a range, as sacct does for tasks not yet split off) and the
    // controller still holds tasks 0 and 1 (0 waiting to start again after two requeues).
    stub(dir, "squeue", "");
    stub(dir, "sacct", "123_1|CANCELLED by 0|0:15\n123_2|COMPLETED|0:0\n123_[3]|PENDING|0:0\n");
    stub(dir, "scontrol",
         "JobId=124 ArrayJobId=123 ArrayTaskId=0 JobName=rockdem-ensemble UserId=root(0) GroupId=root(0) Priority=1 "
         "JobState=REQUEUED Reason=BeginTime Dependency=(null) Requeue=1 Restarts=2 BatchFlag=1 ExitCode=0:0 "
         "RunTime=00:00:00 TimeLimit=00:20:00 Partition=test NumCPUs=1\n"
         "JobId=125 ArrayJobId=123 ArrayTaskId=1 JobName=rockdem-ensemble UserId=root(0) GroupId=root(0) Priority=1 "
         "JobState=CANCELLED Reason=None Dependency=(null) Requeue=1 Restarts=1 BatchFlag=1 ExitCode=0:15 "
         "RunTime=00:00:07 TimeLimit=00:20:00 Partition=test NumCPUs=1\n");
    auto status = run("ensemble status 1 --db e.sqlite --format json", dir);
    INFO(stderr_of(dir));
    REQUIRE(status.code == 0);
    auto s = nlohmann::json::parse(status.out);
    REQUIRE(s["members"].size() == 4);
    auto slurm = [&](int k) { return s["members"][k]["slurm"]; };
    CHECK(slurm(0)["state"] == "REQUEUED");
    CHECK(slurm(0)["source"] == "scontrol");
    CHECK(slurm(0)["restarts"] == 2);
    CHECK(slurm(1)["state"] == "CANCELLED");  // "CANCELLED by 0": the state without who cancelled
    CHECK(slurm(1)["source"] == "sacct");
    CHECK(slurm(1)["restarts"] == 1);
    CHECK(slurm(2)["state"] == "COMPLETED");
    CHECK(slurm(2)["source"] == "sacct");
    CHECK(slurm(2)["restarts"].is_null());
    CHECK(slurm(3)["state"] == "PENDING");
    CHECK(slurm(3)["source"] == "sacct");
    for (int k = 0; k < 4; ++k) CHECK(s["members"][k]["member_store"].is_null());  // no task has run

    // The commands were asked in the forms whose output the stubs print.
    CHECK(recorded_args(dir, "squeue") == std::vector<std::string>{"-h", "-r", "-j", "123", "-o", "%i|%T|%r"});
    CHECK(recorded_args(dir, "sacct") ==
          std::vector<std::string>{"-n", "-P", "-X", "-j", "123", "-o", "JobID,State,ExitCode"});
    CHECK(recorded_args(dir, "scontrol") == std::vector<std::string>{"show", "job", "-o", "123"});

    // The states are recorded: `show` (which asks Slurm nothing) answers them.
    auto shown = nlohmann::json::parse(run("ensemble show 1 --db e.sqlite", dir).out);
    CHECK(shown["members"][0]["state"] == "requeued");
    CHECK(shown["members"][1]["state"] == "cancelled");
    CHECK(shown["members"][2]["state"] == "completed");
    CHECK(shown["members"][3]["state"] == "pending");
    CHECK(shown["members"][0]["slurm_restarts"] == 2);

    // The text form: one row per task with Slurm's state and the restarts.
    auto text = run("ensemble status 1 --db e.sqlite", dir);
    REQUIRE(text.code == 0);
    CHECK(text.out.find("array job 123") != std::string::npos);
    std::istringstream rows(text.out);
    std::vector<std::string> lines;
    for (std::string line; std::getline(rows, line);) lines.push_back(line);
    REQUIRE(lines.size() == 6);
    CHECK(lines[2].find("REQUEUED") != std::string::npos);
    CHECK(lines[3].find("CANCELLED") != std::string::npos);
    CHECK(lines[4].find("COMPLETED") != std::string::npos);
    CHECK(lines[5].find("PENDING") != std::string::npos);

    // A failing squeue (the controller forgot the job) changes nothing: sacct still answers.
    stub(dir, "squeue", "slurm_load_jobs error: Invalid job id specified\n", 1);
    stub(dir, "scontrol", "slurm_load_jobs error: Invalid job id specified\n", 1);
    auto later = nlohmann::json::parse(run("ensemble status 1 --db e.sqlite --format json", dir).out);
    CHECK(later["members"][2]["slurm"]["state"] == "COMPLETED");
    CHECK(later["members"][2]["slurm"]["source"] == "sacct");
    CHECK(later["members"][0]["slurm"]["state"].is_null());  // nobody knows task 0 now
    CHECK(later["members"][0]["state"] == "requeued");       // the last state seen stays recorded
}
