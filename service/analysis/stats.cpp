#include "analysis/stats.hpp"

#include "rockdem/enum_names.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <thread>

#include "analysis/distribution_fit.hpp"
#include "analysis/scaling_relation.hpp"

namespace rockdem::analysis {

namespace {

using nlohmann::json;

// The bursts of one phase of every run, in time order per run. A burst is pre-peak when it
// starts before the peak step, so within a run the pre-peak bursts are a prefix and the
// post-peak ones the rest: each phase is a view, nothing is copied.
struct PhaseSelection {
    std::vector<std::span<const Burst>> per_run;
    bool available = true;
};

PhaseSelection select_phase(std::span<const RunBursts> runs, const std::string& phase) {
    PhaseSelection s;
    if (phase != "all" && phase != "pre" && phase != "post")
        throw std::invalid_argument("stats: phase '" + phase + "' is not one of all, pre, post");
    bool any_phase = false;
    for (const auto& r : runs) {
        std::span<const Burst> all(r.bursts);
        auto first_post = std::partition_point(all.begin(), all.end(), [](const Burst& b) {
            return b.phase && *b.phase == BurstPhase::pre;
        });
        const auto split = static_cast<std::size_t>(first_post - all.begin());
        const bool has_phase = !all.empty() && all.front().phase.has_value();
        any_phase = any_phase || has_phase;
        if (phase == "all") s.per_run.push_back(all);
        else if (!has_phase) s.per_run.push_back({});
        else if (phase == "pre") s.per_run.push_back(all.first(split));
        else s.per_run.push_back(all.subspan(split));
    }
    s.available = phase == "all" || any_phase;
    return s;
}

// Values of one quantity with the run each came from. Distributions are fitted on values > 0:
// `excluded` counts the phase's bursts left out (no value, 0 or not finite), `single_break`
// those of them that are single breaks (T = 0 by definition).
struct Column {
    std::vector<double> values;
    std::vector<int> group;
    int64_t excluded = 0, single_break = 0;
};

// A quantity of a burst.
using Getter = std::optional<double> (*)(const Burst&);

Column column(const PhaseSelection& sel, Getter get) {
    Column c;
    std::size_t n = 0;
    for (const auto& run : sel.per_run) n += run.size();
    c.values.reserve(n);
    c.group.reserve(n);
    for (std::size_t r = 0; r < sel.per_run.size(); ++r)
        for (const auto& b : sel.per_run[r]) {
            if (auto v = get(b); v && *v > 0 && std::isfinite(*v)) {
                c.values.push_back(*v), c.group.push_back(static_cast<int>(r));
            } else {
                ++c.excluded;
                c.single_break += b.size == 1;
            }
        }
    return c;
}

std::optional<double> size_of(const Burst& b) { return static_cast<double>(b.size); }
std::optional<double> energy_of(const Burst& b) { return b.energy; }
// T = t_Δ − t_1 (docs/model.md §7.3): 0 for a single break, so durations are fitted over the
// bursts with T > 0 and ⟨T⟩(Δ) over Δ ≥ 2.
std::optional<double> duration_of(const Burst& b) { return b.duration; }
std::optional<double> waiting_of(const Burst& b) { return b.wait_after; }
std::optional<double> wait_before_of(const Burst& b) { return b.wait_before; }

json scaling_of(const PhaseSelection& sel, Getter get, int bpd, double min_size = 1) {
    std::vector<double> x, y;
    std::size_t n = 0;
    for (const auto& run : sel.per_run) n += run.size();
    x.reserve(n);
    y.reserve(n);
    for (const auto& run : sel.per_run)
        for (const auto& b : run)
            if (auto v = get(b)) x.push_back(static_cast<double>(b.size)), y.push_back(*v);
    return scaling_relation(x, y, {.bins_per_decade = bpd, .min_size = min_size});
}

// α_pred = (τ + ν − 1)/ν with first-order error propagation, against the measured exponent.
json scaling_check(const json& tau_fit, const json& nu_rel, const json& measured_fit) {
    if (tau_fit.is_null() || measured_fit.is_null() || nu_rel["exponent"].is_null()) return nullptr;
    auto num = [](const json& j) { return j.is_number() ? j.get<double>() : NAN; };
    const double tau = num(tau_fit["exponent"]), tau_e = num(tau_fit["exponent_err"]);
    const double nu = num(nu_rel["exponent"]), nu_e = num(nu_rel["exponent_err"]);
    const double m = num(measured_fit["exponent"]), m_e = num(measured_fit["exponent_err"]);
    const double pred = (tau + nu - 1) / nu;
    const double pred_e = std::sqrt(std::pow(tau_e / nu, 2) + std::pow((1 - tau) / (nu * nu) * nu_e, 2));
    const double err = std::sqrt(pred_e * pred_e + m_e * m_e);
    const double z = (m - pred) / err;
    auto f = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    return {{"measured", m}, {"measured_err", f(m_e)}, {"predicted", pred}, {"predicted_err", f(pred_e)},
            {"z", f(z)}, {"agree_within_2_sigma", std::isfinite(z) ? json(std::abs(z) <= 2) : json(nullptr)}};
}

// Runs independent jobs on a few threads; each job writes only its own result slot.
void run_parallel(std::vector<std::function<void()>>& jobs, int threads) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (std::size_t k; (k = next++) < jobs.size();) jobs[k]();
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

}  // namespace

}  // namespace rockdem::analysis

namespace rockdem {
template <>
struct EnumNames<analysis::ClampedBreaks> {  // the `clamped` option's and the answer's words
    static constexpr std::array<std::string_view, 2> names{"include", "exclude"};
};
}  // namespace rockdem

namespace rockdem::analysis {

const char* clamped_name(ClampedBreaks c) { return c_name_of(c); }

ClampedBreaks parse_clamped(const std::string& text) {
    if (auto c = enum_from_name<ClampedBreaks>(text)) return *c;
    throw std::invalid_argument("clamped: '" + text + "' is not include or exclude");
}

json compute_stats(std::span<const RunBursts> runs, double tc, const StatsOptions& opt) {
    json out;
    out["tc"] = tc;
    out["runs"] = json::array();
    for (const auto& r : runs) {
        json peak = r.peak ? json{{"step", r.peak->step}, {"strain", r.peak->strain}, {"stress", r.peak->stress}}
                           : json(nullptr);
        out["runs"].push_back({{"run", r.run_id}, {"tc", r.tc}, {"bursts", r.bursts.size()}, {"peak", peak},
                               {"clamped_excluded", r.clamped_excluded}, {"clamped_unknown", r.clamped_unknown},
                               {"onset", onset_json(r.onset)}});
    }
    out["clamped"] = clamped_name(opt.clamped);
    out["peak_strain"] = runs.size() == 1 && runs[0].peak ? json(runs[0].peak->strain) : json(nullptr);
    const bool by_run = runs.size() >= 2;
    out["bootstrap"] = opt.bootstrap;
    out["bootstrap_unit"] = by_run ? "run" : "burst";

    struct Quantity {
        const char* name;
        Getter get;
        bool discrete;
    };
    const Quantity quantities[] = {{"size", size_of, true}, {"energy", energy_of, false},
                                   {"duration", duration_of, false}, {"waiting", waiting_of, false}};

    // C(r) windows are cut once per run from all its bursts; each phase shows its own windows.
    std::vector<CorrelationWindows> corr(runs.size());
    std::vector<std::function<void()>> jobs;
    for (std::size_t r = 0; r < runs.size(); ++r)
        jobs.push_back([&, r] { corr[r] = correlation_windows(runs[r].bursts, runs[r].geometry, opt.correlation_window); });

    std::vector<PhaseSelection> selections;
    for (const auto& p : opt.phases) selections.push_back(select_phase(runs, p));
    std::vector<json> phase_json(opt.phases.size());
    // Distribution fits dominate the cost: one job per (phase, quantity), the rest per phase.
    std::vector<std::vector<json>> dist(opt.phases.size(), std::vector<json>(4));
    for (std::size_t p = 0; p < opt.phases.size(); ++p) {
        if (!selections[p].available) continue;
        for (std::size_t q = 0; q < 4; ++q)
            jobs.push_back([&, p, q] {
                Column c = column(selections[p], quantities[q].get);
                DistributionOptions d;
                d.discrete = quantities[q].discrete;
                d.bootstrap = opt.bootstrap;
                d.seed = opt.seed * 1000003u + p * 16 + q;
                d.scan = {opt.min_tail, opt.max_xmin_candidates};
                d.bins_per_decade = opt.bins_per_decade;
                dist[p][q] = analyse_distribution(c.values, by_run ? std::span<const int>(c.group) : std::span<const int>{},
                                                  static_cast<int>(runs.size()), d);
                dist[p][q]["excluded"] = c.excluded;
                if (quantities[q].get == duration_of) dist[p][q]["single_break"] = c.single_break;
            });
        jobs.push_back([&, p] {
            const auto& sel = selections[p];
            json& P = phase_json[p];
            std::size_t bursts = 0;
            int64_t breaks = 0;
            for (const auto& r : sel.per_run) {
                bursts += r.size();
                for (const auto& b : r) breaks += b.size;
            }
            P["bursts"] = bursts;
            P["breaks"] = breaks;
            P["energy_vs_size"] = scaling_of(sel, energy_of, opt.bins_per_decade);
            P["duration_vs_size"] = scaling_of(sel, duration_of, opt.bins_per_decade, 2);
            P["wait_after_vs_size"] = scaling_of(sel, waiting_of, opt.bins_per_decade);
            P["wait_before_vs_size"] = scaling_of(sel, wait_before_of, opt.bins_per_decade);
            // Sequences in time are per run: windows never straddle two runs.
            json cd = json::array();
            for (std::size_t r = 0; r < sel.per_run.size(); ++r) {
                json a = consecutive_distance(sel.per_run[r], runs[r].geometry, opt.distance_window);
                a["run"] = runs[r].run_id;
                cd.push_back(std::move(a));
            }
            P["consecutive_distance_vs_strain"] = by_run ? cd : cd[0];
        });
    }
    run_parallel(jobs, opt.threads);
    for (std::size_t p = 0; p < opt.phases.size(); ++p) {
        if (!selections[p].available) continue;
        std::optional<BurstPhase> phase;
        if (opt.phases[p] == "pre") phase = BurstPhase::pre;
        if (opt.phases[p] == "post") phase = BurstPhase::post;
        json ci = json::array();
        for (std::size_t r = 0; r < runs.size(); ++r) {
            json b = correlation_integral_json(corr[r], phase);
            b["run"] = runs[r].run_id;
            ci.push_back(std::move(b));
        }
        phase_json[p]["correlation_integral"] = by_run ? ci : ci[0];
    }

    out["phases"] = json::object();
    for (std::size_t p = 0; p < opt.phases.size(); ++p) {
        if (!selections[p].available) {
            out["phases"][opt.phases[p]] = nullptr;
            continue;
        }
        json& P = phase_json[p];
        for (std::size_t q = 0; q < 4; ++q) P[quantities[q].name] = std::move(dist[p][q]);
        P["scaling_checks"] = {
            {"alpha", scaling_check(P["size"]["fit"], P["energy_vs_size"], P["energy"]["fit"])},
            {"beta", scaling_check(P["size"]["fit"], P["duration_vs_size"], P["duration"]["fit"])}};
        out["phases"][opt.phases[p]] = std::move(P);
    }
    return out;
}

}  // namespace rockdem::analysis
