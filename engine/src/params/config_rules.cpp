#include "rockdem/config_rules.hpp"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace rockdem {

namespace {

constexpr double kMaxSeed = 9007199254740992.0;  // 2^53: every seed a JSON number holds exactly
constexpr double kMaxCheckpointSteps = 1099511627776.0;  // 2^40

bool dt_applies(const RunConfig& c) { return !c.loading.dt_auto; }
bool dt_auto_applies(const RunConfig& c) { return c.loading.dt_auto; }
bool ramp_applies(const RunConfig& c) { return c.loading.ramp_steps != -1; }  // -1 = measured
bool tc_applies(const RunConfig& c) { return !c.analysis.tc_auto; }

// One row per field: path, member, lo, lo open, hi, hi open, integer, why; the _IF form adds when
// the value is used at all.
#define ROCKDEM_FIELD_IF(path, member, lo, lo_open, hi, hi_open, integer, why, applies)                       \
    FieldRange {                                                                                            \
        path, lo, lo_open, hi, hi_open, integer, why,                                                       \
            [](const RunConfig& c) { return static_cast<double>(c.member); },                               \
            [](RunConfig& c, double x) { c.member = static_cast<decltype(c.member)>(x); }, applies          \
    }
#define ROCKDEM_FIELD(path, member, lo, lo_open, hi, hi_open, integer, why) \
    ROCKDEM_FIELD_IF(path, member, lo, lo_open, hi, hi_open, integer, why, nullptr)

const FieldRange kRanges[] = {
    ROCKDEM_FIELD("seed", seed, 0, false, kMaxSeed, false, true, "a JSON number holds integers up to 2^53 exactly"),
    ROCKDEM_FIELD("threads", threads, 0, false, 256, false, true, "0 = every hardware thread"),
    ROCKDEM_FIELD("sample.particles", sample.particles, 20, false, 1e7, false, true,
                  "fewer than 20 particles leave no solid between the clamps"),
    ROCKDEM_FIELD("sample.radius_ratio", sample.radius_ratio, 1, true, 100, false, false,
                  "R_max/R_min: above 1, and the neighbour grid's cell is set by R_max"),
    ROCKDEM_FIELD("sample.radius_mode", sample.radius_mode, 1, false, 100, false, false, "R̄ in R_min"),
    ROCKDEM_FIELD("sample.radius_sigma", sample.radius_sigma, 0, true, 5, false, false, "σ_R of the log-normal"),
    ROCKDEM_FIELD("sample.density", sample.density, 0, true, 1e6, false, false, "ρ"),
    ROCKDEM_FIELD("sample.deposition.friction", sample.deposition.friction, 0, false, 10, false, false, "μ_dep"),
    ROCKDEM_FIELD("sample.deposition.rolling_friction", sample.deposition.rolling_friction, 0, false, 1, false, false,
                  "μ_r"),
    ROCKDEM_FIELD("sample.deposition.gravity", sample.deposition.gravity, 0, true, 1e-2, false, false,
                  "g_dep; larger falls too fast for the deposition's Δt"),
    ROCKDEM_FIELD("sample.deposition.drag", sample.deposition.drag, 0, false, 1, false, false, "γ_g in 1/τ0"),
    ROCKDEM_FIELD("sample.deposition.batch", sample.deposition.batch, 1, false, 100000, false, true,
                  "particles inserted at once"),
    ROCKDEM_FIELD("beams.gap_tolerance", beams.gap_tolerance, 0, false, 10, false, false, "g_tol / min(R_i, R_j)"),
    ROCKDEM_FIELD("beams.radius_factor", beams.radius_factor, 0, true, 2, false, false, "λ"),
    ROCKDEM_FIELD("beams.youngs_modulus", beams.youngs_modulus, 0, true, 1e6, false, false, "E_b"),
    ROCKDEM_FIELD("beams.poisson", beams.poisson, 0, false, 0.5, true, false, "ν_b; 0.5 makes G = E/3 singular"),
    ROCKDEM_FIELD("beams.eps_th", beams.eps_th, 0, true, 1, false, false, "ε_th"),
    ROCKDEM_FIELD("beams.theta_th_deg", beams.theta_th_deg, 0, true, 180, false, false, "Θ_th in degrees"),
    ROCKDEM_FIELD("beams.damping", beams.damping, 0, false, 100, false, false, "β in τ0"),
    ROCKDEM_FIELD("contacts.youngs_modulus", contacts.youngs_modulus, 0, true, 1e6, false, false, "E_p in E_b"),
    ROCKDEM_FIELD("contacts.poisson", contacts.poisson, 0, false, 0.5, true, false, "ν_p"),
    ROCKDEM_FIELD("contacts.damping", contacts.damping, 0, false, 1e4, false, false, "A in τ0"),
    ROCKDEM_FIELD("contacts.friction", contacts.friction, 0, false, 10, false, false, "μ"),
    ROCKDEM_FIELD_IF("loading.dt", loading.dt, 0, true, 10, false, false, "Δt in τ0 (unless \"auto\")", dt_applies),
    ROCKDEM_FIELD_IF("loading.dt_factor", loading.dt_factor, 0, true, 1, false, false,
                     "\"auto\" Δt as a fraction of min √(m/K) (§5.4)", dt_auto_applies),
    ROCKDEM_FIELD("loading.strain_rate_per_step", loading.strain_rate_per_step, 0, true, 1e-2, true, false,
                  "ε̇Δt; the platen must move less than 1 % per step"),
    ROCKDEM_FIELD("loading.clamp_thickness", loading.clamp_thickness, 0, true, 1000, false, false, "h_cl in R_min"),
    ROCKDEM_FIELD_IF("loading.ramp_steps", loading.ramp_steps, 0, false, 1e8, false, true,
                     "steps of the platen's ramp (unless \"auto\")", ramp_applies),
    ROCKDEM_FIELD("loading.stop_stress_fraction", loading.stop_stress_fraction, 0, false, 1, true, false,
                  "0 = load on to max_strain"),
    ROCKDEM_FIELD("loading.max_strain", loading.max_strain, 0, true, 1, true, false,
                  "a strain of 1 closes the platens"),
    ROCKDEM_FIELD("loading.strain_per_tc", loading.strain_per_tc, 0, true, 1e-2, true, false,
                  "strain per crossing time (physical time)"),
    ROCKDEM_FIELD("loading.curve_interval", loading.curve_interval, 1, false, 1e6, false, true,
                  "steps between curve points"),
    ROCKDEM_FIELD("loading.quiet_tc", loading.quiet_tc, 1, false, 100, false, false,
                  "adiabatic hold: below 1 t_c a burst could still be running"),
    ROCKDEM_FIELD_IF("analysis.tc", analysis.tc, 0, true, 1e12, false, false, "t_c in steps (unless \"auto\")",
                     tc_applies),
    ROCKDEM_FIELD("checkpoint.every_steps", checkpoint.every_steps, 0, false, kMaxCheckpointSteps, false, true,
                  "0 = no step trigger"),
    ROCKDEM_FIELD("checkpoint.every_seconds", checkpoint.every_seconds, 0, false, 1e7, false, false,
                  "0 = no time trigger"),
};
#undef ROCKDEM_FIELD
#undef ROCKDEM_FIELD_IF

std::string short_number(double x) {
    // Whole numbers in full (1000000, not 1e+06), as the reference writes them.
    if (std::floor(x) == x && std::fabs(x) < 1e15) return std::to_string(static_cast<int64_t>(x));
    std::ostringstream os;
    os.precision(10);
    os << x;
    return os.str();
}

}  // namespace

bool FieldRange::admits(double x) const {
    if (!std::isfinite(x)) return false;
    if (integer && std::floor(x) != x) return false;
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

std::string FieldRange::interval() const {
    auto text = [&](double x) { return integer ? std::to_string(static_cast<int64_t>(x)) : short_number(x); };
    return std::string(lo_open ? "(" : "[") + text(lo) + ", " + text(hi) + (hi_open ? ")" : "]");
}

std::span<const FieldRange> field_ranges() { return kRanges; }

const FieldRange* find_field_range(std::string_view field) {
    for (const FieldRange& r : field_ranges())
        if (field == r.field) return &r;
    return nullptr;
}

std::vector<ConfigIssue> check_run_config(const RunConfig& c) {
    std::vector<ConfigIssue> issues;
    for (const FieldRange& r : field_ranges()) {
        if (r.applies && !r.applies(c)) continue;
        const double x = r.get(c);
        if (!r.admits(x)) issues.push_back({r.field, "must be in " + r.interval() + ", got " + short_number(x)});
    }
    if (c.sample.radius_mode > c.sample.radius_ratio)
        issues.push_back({"sample.radius_mode", "must not exceed sample.radius_ratio"});
    if (c.sample.deposition.method != "dynamic")
        issues.push_back({"sample.deposition.method",
                          "must be \"dynamic\", got \"" + c.sample.deposition.method + "\""});
    if (c.sample.file.empty() != c.sample.beams_file.empty())
        issues.push_back({c.sample.file.empty() ? "sample.file" : "sample.beams_file",
                          "sample.file and sample.beams_file go together"});
    return issues;
}

void require_valid(const RunConfig& config) {
    const auto issues = check_run_config(config);
    if (issues.empty()) return;
    std::string m;
    for (const auto& i : issues) m += (m.empty() ? "" : "; ") + i.field + ": " + i.message;
    throw std::invalid_argument(m);
}

}  // namespace rockdem
