// The one table of configuration ranges (rockdem/config_rules.hpp) against what the engine runs:
// every boundary the table accepts is accepted, every value just outside is refused naming its
// field, and the accepted boundaries of the loading's fields run steps on a small lattice.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "../loading/lattice_samples.hpp"
#include "rockdem/config_rules.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

/// A value strictly inside an open end, or just outside a closed one.
double nudge(double bound, double direction, bool integer) {
    if (integer) {
        // Beyond 2^53 the next integer is not a double: take the next representable one.
        const double next = bound + direction;
        return next != bound ? next : std::nextafter(bound, direction * std::numeric_limits<double>::infinity());
    }
    const double step = std::max(std::fabs(bound), 1.0) * 1e-9;
    return bound + direction * step;
}

struct Probe {
    double value;
    bool accepted;
};

/// The four values around a row's two ends and whether the table must accept them.
std::vector<Probe> probes(const FieldRange& r) {
    return {{r.lo_open ? nudge(r.lo, +1, r.integer) : r.lo, true},
            {r.lo_open ? r.lo : nudge(r.lo, -1, r.integer), false},
            {r.hi_open ? nudge(r.hi, -1, r.integer) : r.hi, true},
            {r.hi_open ? r.hi : nudge(r.hi, +1, r.integer), false}};
}

bool names(const std::vector<ConfigIssue>& issues, const std::string& field) {
    for (const auto& i : issues)
        if (i.field == field) return true;
    return false;
}

bool is_section(const FieldRange& r, const char* prefix) { return std::string(r.field).rfind(prefix, 0) == 0; }

/// The lattice's loading configuration: short clamps, a short ramp, affine c_L.
RunConfig lattice_config() {
    RunConfig c;
    c.threads = 1;
    c.loading.clamp_thickness = 1.5;
    c.loading.ramp_steps = 10;
    c.loading.wave_speed = WaveSpeedSource::affine;
    return c;
}

}  // namespace

TEST_CASE("the defaults pass the table and every row names a field of the configuration", "[params]") {
    CHECK(check_run_config(RunConfig{}).empty());
    CHECK(field_ranges().size() >= 30);
    for (const FieldRange& r : field_ranges()) {
        INFO(r.field);
        CHECK(find_field_range(r.field) == &r);
        CHECK(r.lo < r.hi);
        // The setter and getter address the same member.
        RunConfig c;
        const double inside = probes(r)[0].value;
        r.set(c, inside);
        CHECK(r.get(c) == Approx(inside).epsilon(1e-12));
    }
}

TEST_CASE("each boundary the table accepts passes and each value just outside is refused with its field", "[params]") {
    for (const FieldRange& r : field_ranges()) {
        for (const Probe& p : probes(r)) {
            RunConfig c;
            if (r.applies && !r.applies(c)) {
                // Δt and t_c: the value only counts when it is not "auto".
                c.loading.dt_auto = false;
                c.analysis.tc_auto = false;
                if (c.loading.ramp_steps == -1) c.loading.ramp_steps = 0;
            }
            if (std::string(r.field) == "loading.dt_factor") c.loading.dt_auto = true;  // only "auto" reads it
            if (std::string(r.field) == "sample.radius_mode") c.sample.radius_ratio = 100;
            if (std::string(r.field) == "sample.radius_ratio") c.sample.radius_mode = 1;
            r.set(c, p.value);
            // ramp_steps = -1 is "auto", not a value below the range.
            if (!p.accepted && r.applies && !r.applies(c)) r.set(c, p.value - 1);
            INFO(r.field << " = " << r.get(c));
            const auto issues = check_run_config(c);
            if (p.accepted)
                CHECK(issues.empty());
            else
                CHECK(names(issues, r.field));
        }
    }
    RunConfig nan;
    nan.beams.eps_th = std::numeric_limits<double>::quiet_NaN();
    CHECK(names(check_run_config(nan), "beams.eps_th"));
}

TEST_CASE("the rules between fields are the table's too", "[params]") {
    RunConfig c;
    c.sample.radius_mode = 30;
    c.sample.radius_ratio = 20;
    CHECK(names(check_run_config(c), "sample.radius_mode"));
    c = RunConfig{};
    c.sample.deposition.method = "geometric";
    CHECK(names(check_run_config(c), "sample.deposition.method"));
    c = RunConfig{};
    c.sample.file = "p.txt";
    CHECK(names(check_run_config(c), "sample.beams_file"));
    c = RunConfig{};
    c.loading.dt_auto = true;
    c.loading.dt = -1;  // not used: Δt is "auto"
    CHECK(check_run_config(c).empty());
}

TEST_CASE("the loading's accepted boundaries run steps and the refused ones stop before the first", "[params]") {
    testing::LatticeSpec spec;
    spec.nx = spec.ny = 3;
    spec.nz = 6;
    const Sample s = testing::lattice_sample(spec);
    for (const FieldRange& r : field_ranges()) {
        if (!(is_section(r, "beams.") || is_section(r, "contacts.") || is_section(r, "loading.") ||
              is_section(r, "analysis.") || is_section(r, "checkpoint.") || is_section(r, "seed")))
            continue;
        for (const Probe& p : probes(r)) {
            RunConfig c = lattice_config();
            c.loading.dt_auto = false;
            c.analysis.tc_auto = false;
            // Clamps thicker than this lattice leave no free particle: the row's range is about
            // the configuration, the lattice's own limit is tested elsewhere.
            if (std::string(r.field) == "loading.clamp_thickness" && p.value > 1.5) continue;
            if (std::string(r.field) == "loading.dt_factor") c.loading.dt_auto = true;  // only "auto" reads it
            r.set(c, p.value);
            if (!p.accepted && r.applies && !r.applies(c)) r.set(c, p.value - 1);
            INFO(r.field << " = " << r.get(c));
            if (p.accepted) {
                // Large Δt or moduli may go unstable: that is physics, not a refusal.
                int64_t steps = 3;
                try {
                    steps = bench_loading(s, c, 3).steps;
                } catch (const NonFiniteError&) {
                }
                CHECK(steps == 3);
            } else {
                CHECK_THROWS_WITH(bench_loading(s, c, 3), Catch::Contains(r.field));
            }
        }
    }
}

TEST_CASE("preparation refuses a sample field outside the table before depositing anything", "[params]") {
    for (const FieldRange& r : field_ranges()) {
        if (!is_section(r, "sample.")) continue;
        for (const Probe& p : probes(r)) {
            if (p.accepted) continue;
            SampleParams sp;
            RunConfig c;
            r.set(c, p.value);
            sp = c.sample;
            INFO(r.field << " = " << p.value);
            bool called = false;
            CHECK_THROWS_WITH(prepare_sample(sp, BeamParams{}, 1, [&](const Progress&) { called = true; }),
                              Catch::Contains(r.field));
            CHECK_FALSE(called);
        }
    }
}

TEST_CASE("the smallest sample the table accepts prepares into a bonded solid", "[params]") {
    SampleParams sp;
    sp.particles = static_cast<int>(find_field_range("sample.particles")->lo);
    const Sample s = prepare_sample(sp, BeamParams{}, 1);
    CHECK(s.size() >= 10);
    CHECK(!s.bonds.empty());
}
