// The Slurm executor's options (jobs/slurm_executor.cpp, jobs/ensemble.cpp): a configuration's
// `slurm` object becomes the sbatch arguments a cluster needs (partition, account, time limit,
// qos, memory, cpus per task, further flags in order, the script last) and the batch script's
// array, requeue and signal lines; a wrong value is refused with the field named.
#include <catch2/catch.hpp>

#include <algorithm>

#include "jobs/ensemble.hpp"
#include "jobs/slurm_executor.hpp"

using namespace rockdem;

namespace {

jobs::SlurmOptions parsed(const std::string& text, std::vector<config::FieldError>& errors) {
    return jobs::parse_slurm_options(nlohmann::json::parse(text), errors);
}

std::vector<std::string> fields_of(const std::vector<config::FieldError>& errors) {
    std::vector<std::string> out;
    for (const auto& e : errors) out.push_back(e.field);
    return out;
}

}  // namespace

TEST_CASE("the slurm configuration's partition, account, time, qos, mem, cpus and flags become the sbatch arguments",
          "[jobs][slurm]") {
    std::vector<config::FieldError> errors;
    const auto o = parsed(R"({"partition": "short", "account": "rock-lab", "time": "02:30:00", "qos": "low",
                             "mem": "4G", "cpus_per_task": 8,
                             "sbatch_args": ["--comment=ensemble of ten", "--constraint=avx2"]})",
                          errors);
    REQUIRE(errors.empty());
    CHECK(jobs::sbatch_arguments(o, "/shared/ens/ensemble.sbatch") ==
          std::vector<std::string>{"sbatch", "--parsable", "--partition=short", "--account=rock-lab", "--time=02:30:00",
                                   "--qos=low", "--mem=4G", "--cpus-per-task=8", "--comment=ensemble of ten",
                                   "--constraint=avx2", "/shared/ens/ensemble.sbatch"});

    // Nothing configured: one cpu per task and the cluster's defaults for the rest.
    const auto none = parsed("{}", errors);
    REQUIRE(errors.empty());
    CHECK(jobs::sbatch_arguments(none, "s.sbatch") ==
          std::vector<std::string>{"sbatch", "--parsable", "--cpus-per-task=1", "s.sbatch"});
}

TEST_CASE("the batch script is a requeueable array of one task per member that signals before the time limit",
          "[jobs][slurm]") {
    std::vector<config::FieldError> errors;
    auto o = parsed(R"({"signal_seconds": 90})", errors);
    REQUIRE(errors.empty());
    const std::string script = jobs::batch_script(o, "/shared/ens", "/opt/rockdem/bin/rockdem", 4);
    CHECK(script.find("#SBATCH --array=0-3\n") != std::string::npos);
    CHECK(script.find("#SBATCH --requeue\n") != std::string::npos);
    CHECK(script.find("#SBATCH --signal=TERM@90\n") != std::string::npos);
    CHECK(script.find("#SBATCH --output=/shared/ens/logs/task-%a.log\n") != std::string::npos);
    CHECK(script.find("ROCKDEM='/opt/rockdem/bin/rockdem'") != std::string::npos);
    // The check learns how the run ended, so a stop before the first checkpoint is requeued too.
    CHECK(script.find("--check --step-exit \"$step\"") != std::string::npos);
    CHECK(script.find("scontrol requeue") != std::string::npos);
    o.signal_seconds = 0;
    CHECK(jobs::batch_script(o, "/shared/ens", "rockdem", 4).find("--signal") == std::string::npos);
}

TEST_CASE("a slurm configuration with a wrong value is refused with the field named", "[jobs][slurm]") {
    auto refused = [](const std::string& text) {
        std::vector<config::FieldError> errors;
        parsed(text, errors);
        return fields_of(errors);
    };
    using V = std::vector<std::string>;
    CHECK(refused(R"({"cpus_per_task": 0})") == V{"slurm.cpus_per_task"});
    CHECK(refused(R"({"cpus_per_task": "4"})") == V{"slurm.cpus_per_task"});
    CHECK(refused(R"({"cpus_per_task": 2.5})") == V{"slurm.cpus_per_task"});
    CHECK(refused(R"({"cpus_per_task": 1025})") == V{"slurm.cpus_per_task"});
    CHECK(refused(R"({"time": 30})") == V{"slurm.time"});
    CHECK(refused(R"({"partition": ""})") == V{"slurm.partition"});
    CHECK(refused(R"({"account": "a\nb"})") == V{"slurm.account"});
    CHECK(refused(R"({"mem": 4})") == V{"slurm.mem"});
    CHECK(refused(R"({"qos": null})") == V{"slurm.qos"});
    CHECK(refused(R"({"sbatch_args": "--comment=x"})") == V{"slurm.sbatch_args"});
    CHECK(refused(R"({"sbatch_args": ["--comment=x", 3]})") == V{"slurm.sbatch_args"});
    CHECK(refused(R"({"signal_seconds": -1})") == V{"slurm.signal_seconds"});
    CHECK(refused(R"({"nodes": 2})") == V{"slurm.nodes"});
    CHECK(refused(R"(["short"])") == V{"slurm"});
    // Every wrong field is named at once.
    auto several = refused(R"({"cpus_per_task": 0, "time": false, "queue": "x"})");
    std::sort(several.begin(), several.end());
    CHECK(several == V{"slurm.cpus_per_task", "slurm.queue", "slurm.time"});

    // Through the ensemble request: a ValidationError whose field is the slurm one, the message
    // saying what is allowed.
    try {
        jobs::plan_ensemble(nlohmann::json::parse(R"({"sample": {"particles": 300}, "slurm": {"cpus_per_task": 0}})"),
                            {1, 2}, {});
        FAIL("plan_ensemble accepted slurm.cpus_per_task 0");
    } catch (const config::ValidationError& e) {
        REQUIRE(e.errors.size() == 1);
        CHECK(e.errors[0].field == "slurm.cpus_per_task");
        CHECK(e.errors[0].message == "must be an integer from 1 to 1024");
    }
}
