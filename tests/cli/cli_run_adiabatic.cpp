// Adiabatic driving through the real `rockdem run` binary and its store (docs/model.md §6.2):
// the run records how its platen was driven, the hold and the steps it held, and the stored
// events show it — every burst (gaps < t_c) broke at one strain, and a break that came after the
// whole wait (2 t_c here) at a larger one.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "store/store.hpp"

using namespace rockdem;

namespace {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        char templ[] = "/tmp/rockdem-adiabatic-XXXXXX";
        path = mkdtemp(templ);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

int rockdem_run(const std::filesystem::path& config, const std::filesystem::path& db, const std::filesystem::path& log) {
    const std::string cmd = std::string(ROCKDEM_BINARY) + " run " + config.string() + " --db " + db.string() + " >" +
                            log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("rockdem run with adiabatic driving records its hold, and each stored burst broke at one strain",
          "[cli][adiabatic]") {
    TempDir dir;
    const auto db = dir.path / "rockdem.sqlite", config = dir.path / "run.json";
    std::ofstream(config) << R"({"preset": "literal", "seed": 1, "sample": {"particles": 300}, "threads": 1,
        "loading": {"strain_rate_per_step": 1e-6, "driving": "adiabatic", "quiet_tc": 2}, "analysis": {"tc": 40}})";
    const int code = rockdem_run(config, db, dir.path / "run.log");
    INFO(std::ifstream(dir.path / "run.log").rdbuf());
    REQUIRE(code == 0);

    auto store = store::Store::open_readonly(db);
    const auto run = store.get_run(1);
    REQUIRE(run);
    REQUIRE(run->time_scale);
    CHECK(run->time_scale->driving() == Driving::adiabatic);
    CHECK(run->time_scale->hold_steps == 80);  // ⌈2 · 40⌉
    REQUIRE(run->held_steps);
    CHECK(*run->held_steps > 0);
    CHECK(*run->held_steps < run->steps);
    CHECK(run->config_json.find("\"driving\":\"adiabatic\"") != std::string::npos);

    const auto events = store.load_events(1);
    REQUIRE(events.size() > 30);
    int bursts = 1;
    for (std::size_t k = 1; k < events.size(); ++k) {
        const auto &a = events[k - 1], &b = events[k];
        INFO("events " << a.seq << " at t " << a.t << " and " << b.seq << " at t " << b.t);
        REQUIRE(a.strain);
        REQUIRE(b.strain);
        const double gap = b.t - a.t;
        if (gap < run->tc)
            CHECK(*b.strain == *a.strain);  // one burst: the platen stood still
        else
            ++bursts;
        if (gap < static_cast<double>(run->time_scale->hold_steps))
            CHECK(*b.strain == *a.strain);  // still inside the wait of the earlier break
        else
            CHECK(*b.strain > *a.strain);   // the platen moved before the break
    }
    CHECK(bursts > 5);
}
