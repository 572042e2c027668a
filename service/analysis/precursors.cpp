#include "analysis/precursors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "analysis/b_value.hpp"
#include "analysis/failure_forecast.hpp"
#include "analysis/omori.hpp"

namespace rockdem::analysis {
namespace {
using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
template <class T>
json maybe(const std::optional<T>& v) {
    return v ? json(*v) : json(nullptr);
}

void check_options(const PrecursorOptions& o) {
    auto bad = [](const std::string& name, const std::string& why) { throw std::invalid_argument(name + ": " + why); };
    if (!(o.magnitude_bin > 0) || o.magnitude_bin > 2) bad("magnitude-bin", "must be in (0, 2]");
    if (!std::isfinite(o.magnitude_offset)) bad("magnitude-offset", "must be finite");
    if (!std::isfinite(o.mc_correction)) bad("mc-correction", "must be finite");
    if (o.b_window && *o.b_window < 10) bad("b-window", "must be at least 10 bursts");
    if (o.b_step && *o.b_step < 1) bad("b-step", "must be at least 1");
    if (o.main_size && o.main_magnitude) bad("main-size", "give main-size or main-magnitude, not both");
    if (o.main_size && *o.main_size < 1) bad("main-size", "must be at least 1");
    if (o.omori_window && !(*o.omori_window > 0)) bad("omori-window", "must be > 0");
    if (o.rate_window < 1) bad("rate-window", "must be at least 1");
    if (o.fit_points < 3) bad("fit-points", "must be at least 3");
    if (o.axis && *o.axis != "strain" && *o.axis != "time") bad("axis", "'" + *o.axis + "' is not strain or time");
}

// A burst with its magnitude (binned) and what the analyses need of it.
struct Event {
    const Burst* burst;
    double m;
};

std::vector<Event> magnitude_events(const RunBursts& run, const PrecursorOptions& o) {
    std::vector<Event> out;
    for (const auto& b : run.bursts) {
        const double m = magnitude_from_energy(b.energy, o.magnitude_offset);
        if (std::isfinite(m)) out.push_back({&b, bin_magnitude(m, o.magnitude_bin)});
    }
    return out;
}

json b_json(const BValue& b) {
    return {{"b", number(b.b)}, {"b_err", number(b.b_err)}, {"n", b.n}, {"mean_magnitude", number(b.mean)}};
}

json window_json(const BWindow& w, const char* phase) {
    return {{"t_first", w.t_first}, {"t_last", w.t_last}, {"t_mean", w.t_mean}, {"strain_first", number(w.strain_first)},
            {"strain_last", number(w.strain_last)}, {"strain_mean", number(w.strain_mean)}, {"b", number(w.b.b)},
            {"b_err", number(w.b.b_err)}, {"n", w.b.n}, {"phase", phase ? json(phase) : json(nullptr)}};
}

json trend_json(const std::optional<BTrend>& t) {
    if (!t) return nullptr;
    return {{"slope", t->slope}, {"slope_err", t->slope_err}, {"intercept", t->intercept}, {"windows", t->windows}};
}

json fit_json(const std::optional<OmoriFit>& f) {
    if (!f) return nullptr;
    return {{"K", number(f->K)}, {"K_err", number(f->K_err)}, {"p", number(f->p)}, {"p_err", number(f->p_err)},
            {"c", number(f->c)}, {"c_err", number(f->c_err)}, {"c_at_bound", f->c_at_bound}, {"p_at_bound", f->p_at_bound}, {"events", f->events},
            {"sequences", f->sequences}, {"log_likelihood", f->log_likelihood}, {"converged", f->converged}};
}

json rate_json(std::span<const RateBin> bins) {
    json a = json::array();
    for (const auto& b : bins)
        a.push_back({{"tau", b.tau}, {"lo", b.lo}, {"hi", b.hi}, {"rate", b.rate}, {"rate_err", b.rate_err},
                     {"count", b.count}, {"exposure", b.exposure}});
    return a;
}

json sequences_json(std::span<const OmoriSequence> seqs, double tau_min, double c_max) {
    return {{"fit", fit_json(fit_omori(seqs, tau_min / 100, c_max))}, {"rate", rate_json(stacked_rate(seqs, tau_min))},
            {"sequences", seqs.size()}};
}

double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const auto n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// Mean and sample standard deviation of the finite values.
std::pair<double, double> mean_sd(const std::vector<double>& v) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (v.empty()) return {nan, nan};
    double s = 0;
    for (double x : v) s += x;
    const double mean = s / static_cast<double>(v.size());
    if (v.size() < 2) return {mean, nan};
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return {mean, std::sqrt(ss / static_cast<double>(v.size() - 1))};
}

constexpr double kLeadEdges[] = {0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0};
}  // namespace

json compute_precursors(std::span<const PrecursorRun> runs, const PrecursorOptions& o) {
    check_options(o);
    if (runs.empty()) throw std::invalid_argument("run: no runs");
    const double bin = o.magnitude_bin;

    // --- magnitudes, completeness, b of the phases (pooled over the runs) -------------------
    std::vector<std::vector<Event>> events;
    std::vector<double> all_m, pre_m, post_m;
    for (const auto& r : runs) {
        events.push_back(magnitude_events(*r.bursts, o));
        for (const auto& e : events.back()) {
            all_m.push_back(e.m);
            if (e.burst->phase == BurstPhase::pre) pre_m.push_back(e.m);
            if (e.burst->phase == BurstPhase::post) post_m.push_back(e.m);
        }
    }
    if (all_m.empty()) throw std::invalid_argument("run: no burst with a positive energy");
    auto comp = completeness_magnitude(all_m, bin, o.mc_correction);
    const double mc = o.mc ? bin_magnitude(*o.mc, bin) : comp.mc;
    json out;
    json ids = json::array();
    for (const auto& r : runs) ids.push_back(r.bursts->run_id);
    out["runs"] = ids;
    out["magnitude"] = {{"convention", "m = (2/3) log10(E) + offset"}, {"offset", o.magnitude_offset}, {"bin", bin}};
    out["completeness"] = {{"mc", mc},
                           {"mc_given", o.mc.has_value()},
                           {"mc_maxc", comp.mc_maxc},
                           {"correction", comp.correction},
                           {"gft_r", maybe(gft_residual(all_m, mc, bin))},
                           {"mc_gft90", maybe(comp.mc_gft90)},
                           {"mc_gft95", maybe(comp.mc_gft95)},
                           {"bursts", all_m.size()}};
    json fmd = json::array();
    for (const auto& row : magnitude_bins(all_m, bin))
        fmd.push_back({{"m", row.m}, {"count", row.count}, {"cumulative", row.cumulative}});
    out["fmd"] = fmd;
    out["b"] = {{"all", b_json(aki_utsu_b(all_m, mc, bin))},
                {"pre", pre_m.empty() ? json(nullptr) : b_json(aki_utsu_b(pre_m, mc, bin))},
                {"post", post_m.empty() ? json(nullptr) : b_json(aki_utsu_b(post_m, mc, bin))}};

    // --- b in windows, per run, cut within each phase ----------------------------------------
    json bw = json::array();
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto& run = *runs[i].bursts;
        json windows = json::array();
        std::vector<BWindow> pre_windows;
        bool has_strain = true;
        int64_t complete = 0;
        for (const auto& e : events[i]) complete += e.m >= mc - bin / 1000;
        const int64_t window = o.b_window.value_or(std::clamp<int64_t>(complete / 4, 20, 100));
        const int64_t step = o.b_step.value_or(window);
        auto cut = [&](std::optional<BurstPhase> phase) {
            std::vector<MagnitudeEvent> me;
            for (const auto& e : events[i])
                if (!phase || e.burst->phase == phase) {
                    me.push_back({e.burst->first_t, e.burst->strain, e.m});
                    if (!std::isfinite(e.burst->strain)) has_strain = false;
                }
            auto ws = b_windows(me, mc, bin, window, step);
            for (const auto& w : ws) windows.push_back(window_json(w, phase ? phase_name(*phase) : nullptr));
            return ws;
        };
        if (run.peak) {
            pre_windows = cut(BurstPhase::pre);
            cut(BurstPhase::post);
        } else {
            pre_windows = cut(std::nullopt);
        }
        bw.push_back({{"run", run.run_id},
                      {"window", window},
                      {"step", step},
                      {"windows", windows},
                      {"trend", trend_json(b_trend(pre_windows, !has_strain))},
                      {"trend_axis", has_strain ? "strain" : "time"},
                      {"trend_phase", run.peak ? json("pre") : json("all")}});
    }
    out["b_windows"] = {{"window", o.b_window ? json(*o.b_window) : json(nullptr)},
                        {"step", o.b_step ? json(*o.b_step) : json(nullptr)}, {"runs", bw}};

    // --- Omori–Utsu sequences, stacked over main events and runs ------------------------------
    const double main_m = o.main_magnitude.value_or(mc + o.main_above_mc);
    std::vector<OmoriSequence> after, fore, before_peak, control;
    std::mt19937_64 rng(1);  // the control's main events: fixed, so the answer is reproducible
    int64_t mains = 0;
    double tau_min = std::numeric_limits<double>::infinity(), longest = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto& run = *runs[i].bursts;
        if (run.bursts.empty()) continue;
        tau_min = std::min(tau_min, run.tc);
        const double span = run.bursts.back().last_t - run.bursts.front().first_t;
        const double window = o.omori_window.value_or(span / 20);
        longest = std::max(longest, window);
        std::vector<SequenceEvent> se;
        for (const auto& b : run.bursts) {
            const double m = bin_magnitude(magnitude_from_energy(b.energy, o.magnitude_offset), bin);
            const bool main = o.main_size ? b.size >= *o.main_size : (std::isfinite(m) && m >= main_m - bin / 1000);
            se.push_back({b.first_t, b.last_t, main, std::isfinite(m) && m >= mc - bin / 1000});
            mains += main;
        }
        for (auto& q : aftershock_sequences(se, window)) after.push_back(std::move(q));
        // Control: as many main events drawn at random among the run's bursts (the same
        // windows): the decay a changing background rate alone gives the stack.
        const auto run_mains = std::count_if(se.begin(), se.end(), [](const SequenceEvent& e) { return e.main; });
        std::vector<std::size_t> order(se.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::shuffle(order.begin(), order.end(), rng);
        auto shuffled = se;
        for (auto& e : shuffled) e.main = false;
        for (std::ptrdiff_t k = 0; k < run_mains; ++k) shuffled[order[static_cast<std::size_t>(k)]].main = true;
        for (auto& q : aftershock_sequences(shuffled, window)) control.push_back(std::move(q));
        for (auto& q : foreshock_sequences(se, window)) fore.push_back(std::move(q));
        if (run.peak) {
            OmoriSequence q;
            const double tp = static_cast<double>(run.peak->step);
            q.window = tp - run.bursts.front().first_t;
            for (const auto& e : events[i])
                if (e.burst->phase == BurstPhase::pre && e.m >= mc - bin / 1000 && e.burst->last_t < tp)
                    q.tau.push_back(tp - e.burst->last_t);
            if (q.window > 0) before_peak.push_back(std::move(q));
        }
    }
    if (!std::isfinite(tau_min) || !(tau_min > 0)) tau_min = 1;
    double peak_window = 0;
    for (const auto& q : before_peak) peak_window = std::max(peak_window, q.window);
    out["omori"] = {{"main", o.main_size ? json{{"size", *o.main_size}} : json{{"magnitude", main_m}}},
                    {"main_events", mains},
                    {"window", o.omori_window ? json(*o.omori_window) : json(nullptr)},
                    {"tau_min", tau_min},
                    {"aftershocks", sequences_json(after, tau_min, std::max(longest, tau_min))},
                    {"foreshocks", sequences_json(fore, tau_min, std::max(longest, tau_min))},
                    {"aftershocks_control", sequences_json(control, tau_min, std::max(longest, tau_min))},
                    {"before_peak", before_peak.empty() ? json(nullptr)
                                                        : sequences_json(before_peak, tau_min, std::max(peak_window, tau_min))}};

    // --- failure forecast --------------------------------------------------------------------
    bool strains = true;
    for (const auto& r : runs) {
        if (!r.bursts->peak) strains = false;
        for (const auto& b : r.bursts->bursts)
            if (!std::isfinite(b.strain)) strains = false;
    }
    const std::string axis = o.axis.value_or(strains ? "strain" : "time");
    if (axis == "strain" && !strains) throw std::invalid_argument("axis: strain needs every run to have strains and a peak");
    json fruns = json::array();
    struct LeadSample {
        double lead, ffm, naive;   // relative; NaN when no forecast
    };
    std::vector<std::vector<LeadSample>> samples(runs.size());
    for (std::size_t ri = 0; ri < runs.size(); ++ri) {
        const auto& r = runs[ri];
        const auto& run = *r.bursts;
        if (run.bursts.empty()) continue;
        auto x_of = [&](const Burst& b) { return axis == "strain" ? b.strain : b.first_t; };
        double actual = 0;
        std::string source;
        if (o.failure) {
            actual = *o.failure, source = "given";
        } else if (run.peak) {
            actual = axis == "strain" ? run.peak->strain : static_cast<double>(run.peak->step), source = "peak";
        } else {
            const auto big = std::max_element(run.bursts.begin(), run.bursts.end(),
                                              [](const Burst& a, const Burst& b) { return a.energy < b.energy; });
            actual = x_of(*big), source = "largest_burst";
        }
        const double origin = axis == "strain" ? 0 : x_of(run.bursts.front());
        const double scale = actual - origin;
        std::vector<double> x, energy;
        for (const auto& b : run.bursts) {
            if (x_of(b) > actual) break;
            if (!x.empty() && x_of(b) < x.back()) continue;  // a strain that steps back (unloading) adds no event time
            x.push_back(x_of(b));
            energy.push_back(b.energy);
        }
        const auto points = inverse_rates(x, energy, o.rate_window);
        auto replay = replay_forecasts(points, actual, o.fit_points);
        const auto replay_energy = replay_forecasts(points, actual, o.fit_points, true);
        json pj = json::array();
        for (const auto& p : points)
            pj.push_back({{"x", p.x}, {"x_first", p.x_first}, {"x_last", p.x_last}, {"inverse_rate", p.inverse_rate},
                          {"inverse_energy_rate", number(p.inverse_energy_rate)}});
        json fj = json::array();
        // The curve's rows of each fitted span: by bisection when the strain never steps back
        // (a loading curve), else the whole curve is scanned.
        const std::span<const CurveRow> curve(r.curve);
        const bool sorted = std::is_sorted(curve.begin(), curve.end(),
                                           [](const CurveRow& a, const CurveRow& b) { return a.strain < b.strain; });
        auto rows_between = [&](double from, double to) {
            if (!sorted) return curve;
            auto lo = std::lower_bound(curve.begin(), curve.end(), from, [](const CurveRow& c, double v) { return c.strain < v; });
            auto hi = std::upper_bound(lo, curve.end(), to, [](double v, const CurveRow& c) { return v < c.strain; });
            return curve.subspan(static_cast<std::size_t>(lo - curve.begin()), static_cast<std::size_t>(hi - lo));
        };
        for (std::size_t k = 0; k < replay.size(); ++k) {
            auto& f = replay[k];
            if (axis == "strain" && !curve.empty()) {
                const double from = points[k].x_first;  // the first point of this fit
                f.naive = naive_peak_forecast(rows_between(from, f.x_now), from, f.x_now);
                if (f.naive) f.naive_error = *f.naive - actual;
            }
            const auto& fe = replay_energy[k];
            fj.push_back({{"x_now", f.x_now},
                          {"lead", f.lead},
                          {"failure", f.forecast ? json(f.forecast->failure) : json(nullptr)},
                          {"failure_err", f.forecast ? number(f.forecast->failure_err) : json(nullptr)},
                          {"error", maybe(f.error)},
                          {"energy_failure", fe.forecast ? json(fe.forecast->failure) : json(nullptr)},
                          {"energy_error", maybe(fe.error)},
                          {"naive", maybe(f.naive)},
                          {"naive_error", maybe(f.naive_error)}});
            if (scale > 0)
                samples[ri].push_back({f.lead / scale, f.error ? *f.error / scale : NAN,
                                       f.naive_error ? *f.naive_error / scale : NAN});
        }
        fruns.push_back({{"run", run.run_id}, {"actual", actual}, {"actual_source", source}, {"origin", origin},
                         {"points", pj}, {"forecasts", fj}});
    }
    // Errors against lead (relative to actual − origin): per run the median |error| in each
    // lead bin, then mean and sd of those medians over the runs.
    json by_lead = json::array();
    for (std::size_t b = 0; b + 1 < std::size(kLeadEdges); ++b) {
        const double lo = kLeadEdges[b], hi = kLeadEdges[b + 1];
        std::vector<double> ffm_runs, naive_runs;
        int64_t count = 0, ffm_made = 0, naive_made = 0;
        for (const auto& run_samples : samples) {
            std::vector<double> ffm, naive;
            for (const auto& s : run_samples) {
                if (s.lead < lo || s.lead >= hi) continue;
                ++count;
                if (std::isfinite(s.ffm)) ffm.push_back(std::abs(s.ffm)), ++ffm_made;
                if (std::isfinite(s.naive)) naive.push_back(std::abs(s.naive)), ++naive_made;
            }
            if (!ffm.empty()) ffm_runs.push_back(median(ffm));
            if (!naive.empty()) naive_runs.push_back(median(naive));
        }
        const auto [fm, fs] = mean_sd(ffm_runs);
        const auto [nm, ns] = mean_sd(naive_runs);
        by_lead.push_back({{"lead_lo", lo}, {"lead_hi", hi}, {"forecasts", count}, {"ffm_made", ffm_made},
                           {"naive_made", naive_made}, {"ffm_abs_rel_error", number(fm)}, {"ffm_abs_rel_error_sd", number(fs)},
                           {"ffm_runs", ffm_runs.size()}, {"naive_abs_rel_error", number(nm)},
                           {"naive_abs_rel_error_sd", number(ns)}, {"naive_runs", naive_runs.size()}});
    }
    out["forecast"] = {{"axis", axis}, {"rate_window", o.rate_window}, {"fit_points", o.fit_points},
                       {"runs", fruns}, {"by_lead", by_lead}};
    return out;
}

namespace {
std::string fmt(const json& v, int precision = 3) {
    if (v.is_null()) return "-";
    if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
    std::ostringstream s;
    s.precision(precision);
    s << v.get<double>();
    return s.str();
}
std::string pm(const json& block, const char* value, const char* err, int precision = 3) {
    if (block.is_null()) return "-";
    return fmt(block[value], precision) + " ± " + fmt(block[err], 2);
}
// An Omori parameter: "(at bound)" instead of an error when the fit ended at its bound.
std::string fit_pm(const json& f, const char* value, const char* err, const char* bound) {
    if (f.is_null()) return "-";
    if (f.value(bound, false)) return fmt(f[value]) + " (at bound)";
    return pm(f, value, err);
}
}  // namespace

std::string precursors_text(const json& a) {
    std::ostringstream s;
    const auto& c = a["completeness"];
    s << "runs " << a["runs"].dump() << ", " << fmt(c["bursts"]) << " bursts with energy\n";
    s << "Mc " << fmt(c["mc"]) << " (max. curvature " << fmt(c["mc_maxc"]) << " + " << fmt(c["correction"])
      << "; GFT R " << fmt(c["gft_r"]) << " %, Mc90 " << fmt(c["mc_gft90"]) << ", Mc95 " << fmt(c["mc_gft95"]) << ")\n";
    for (const char* ph : {"all", "pre", "post"})
        if (!a["b"][ph].is_null())
            s << "b " << ph << ": " << pm(a["b"][ph], "b", "b_err") << " (n = " << fmt(a["b"][ph]["n"]) << ")\n";
    for (const auto& r : a["b_windows"]["runs"]) {
        s << "run " << r["run"] << ": " << r["windows"].size() << " b windows";
        if (!r["trend"].is_null())
            s << ", db/d" << r["trend_axis"].get<std::string>() << " (" << r["trend_phase"].get<std::string>()
              << ") = " << pm(r["trend"], "slope", "slope_err");
        s << "\n";
    }
    const auto& om = a["omori"];
    s << "main events " << om["main_events"] << " (" << om["main"].dump() << ")\n";
    for (const char* k : {"aftershocks", "aftershocks_control", "foreshocks", "before_peak"}) {
        if (om[k].is_null()) continue;
        const auto& f = om[k]["fit"];
        s << k << ": " << om[k]["sequences"] << " sequences";
        if (!f.is_null())
            s << ", p = " << fit_pm(f, "p", "p_err", "p_at_bound") << ", c = " << fit_pm(f, "c", "c_err", "c_at_bound")
              << ", K = " << pm(f, "K", "K_err")
              << " (" << f["events"] << " events)";
        s << "\n";
    }
    const auto& fc = a["forecast"];
    s << "failure forecast on " << fc["axis"].get<std::string>() << " (|error| / failure point, mean ± sd over runs):\n";
    for (const auto& b : fc["by_lead"]) {
        if (b["forecasts"] == 0) continue;
        s << "  lead " << fmt(b["lead_lo"]) << "-" << fmt(b["lead_hi"]) << ": FFM " << pm(b, "ffm_abs_rel_error", "ffm_abs_rel_error_sd")
          << ", naive " << pm(b, "naive_abs_rel_error", "naive_abs_rel_error_sd") << " (" << b["forecasts"] << " forecasts)\n";
    }
    return s.str();
}

std::string precursors_markdown(const json& a) {
    std::ostringstream s;
    const auto& c = a["completeness"];
    s << "| Mc | Mc (max. curvature) | GFT R at Mc | Mc (GFT 90 %) | Mc (GFT 95 %) | bursts |\n| --- | --- | --- | --- | --- | --- |\n";
    s << "| " << fmt(c["mc"]) << " | " << fmt(c["mc_maxc"]) << " | " << fmt(c["gft_r"]) << " % | " << fmt(c["mc_gft90"]) << " | "
      << fmt(c["mc_gft95"]) << " | " << fmt(c["bursts"]) << " |\n\n";
    s << "| phase | b | n |\n| --- | --- | --- |\n";
    for (const char* ph : {"all", "pre", "post"})
        if (!a["b"][ph].is_null()) s << "| " << ph << " | " << pm(a["b"][ph], "b", "b_err") << " | " << fmt(a["b"][ph]["n"]) << " |\n";
    s << "\n| run | b windows | trend axis | db/dx (pre) |\n| --- | --- | --- | --- |\n";
    for (const auto& r : a["b_windows"]["runs"])
        s << "| " << r["run"] << " | " << r["windows"].size() << " | " << r["trend_axis"].get<std::string>() << " | "
          << pm(r["trend"], "slope", "slope_err") << " |\n";
    s << "\n| sequences | count | events | p | c | K |\n| --- | --- | --- | --- | --- | --- |\n";
    const auto& om = a["omori"];
    for (const char* k : {"aftershocks", "aftershocks_control", "foreshocks", "before_peak"}) {
        if (om[k].is_null()) continue;
        const auto& f = om[k]["fit"];
        s << "| " << k << " | " << om[k]["sequences"] << " | " << (f.is_null() ? "-" : fmt(f["events"])) << " | "
          << fit_pm(f, "p", "p_err", "p_at_bound") << " | " << fit_pm(f, "c", "c_err", "c_at_bound") << " | " << pm(f, "K", "K_err")
          << " |\n";
    }
    s << "\n| lead (fraction of the failure point) | forecasts | FFM abs. rel. error | naive abs. rel. error |\n"
         "| --- | --- | --- | --- |\n";
    for (const auto& b : a["forecast"]["by_lead"])
        if (b["forecasts"] != 0)
            s << "| " << fmt(b["lead_lo"]) << "–" << fmt(b["lead_hi"]) << " | " << b["forecasts"] << " | "
              << pm(b, "ffm_abs_rel_error", "ffm_abs_rel_error_sd") << " | " << pm(b, "naive_abs_rel_error", "naive_abs_rel_error_sd")
              << " |\n";
    return s.str();
}

}  // namespace rockdem::analysis
