#include "analysis/precursors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "analysis/b_value.hpp"
#include "analysis/failure_forecast.hpp"
#include "analysis/omori.hpp"
#include "analysis/sample_spread.hpp"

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

// `fitted`: the fit of these very sequences when already made (a single run's pooled stack is
// its own), else it is made here.
json sequences_json(std::span<const OmoriSequence> seqs, double tau_min, double c_max,
                    const std::optional<OmoriFit>* fitted = nullptr) {
    const auto fit = fitted ? *fitted : fit_omori(seqs, tau_min / 100, c_max);
    return {{"fit", fit_json(fit)}, {"rate", rate_json(stacked_rate(seqs, tau_min))}, {"sequences", seqs.size()}};
}

double median(const std::vector<double>& v) { return finite_median(v); }

json spread_json(const std::vector<double>& values) {
    const auto s = sample_spread(values);
    return {{"mean", number(s.mean)}, {"sd", number(s.sd)}, {"median", number(s.median)}, {"min", number(s.min)},
            {"max", number(s.max)}, {"runs", s.runs}};
}

constexpr double kLeadEdges[] = {0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0};
// b against the axis relative to the failure point (ε/ε_c): finer towards it, every burst past
// it in one open bin (the runs stop soon after the peak); a bin's b needs 20 bursts ≥ Mc.
constexpr double kBBinEdges[] = {0, 0.5, 0.7, 0.8, 0.9, 0.95, 0.98, 1.0, std::numeric_limits<double>::infinity()};
constexpr int64_t kBBinMinBursts = 20;
// Tolerances of the reliable lead (|error| / failure point).
constexpr double kTolerances[] = {0.02, 0.05, 0.1, 0.2};

// The Omori sequences of one run, by kind (the answer's names); fitted per run and pooled.
constexpr const char* kSequenceKinds[] = {"aftershocks", "aftershocks_pre", "aftershocks_post", "aftershocks_control",
                                          "foreshocks", "before_peak"};
using RunSequences = std::map<std::string, std::vector<OmoriSequence>>;

json p_json(const std::optional<OmoriFit>& f) {
    if (!f) return nullptr;
    return {{"p", number(f->p)}, {"p_err", number(f->p_err)}, {"c", number(f->c)}, {"p_at_bound", f->p_at_bound},
            {"c_at_bound", f->c_at_bound}, {"events", f->events}, {"sequences", f->sequences}};
}
// p of a run's fit, NaN when there is none or it ended at its bound (no estimate to average).
double p_value(const std::optional<OmoriFit>& f) {
    return f && !f->p_at_bound ? f->p : std::numeric_limits<double>::quiet_NaN();
}

struct LeadSample {
    double lead, ffm, naive;   // relative to the failure point; NaN when no forecast
};
// One run's forecasts in a lead bin [lo, hi): the median |error|, the median signed error (of
// the FFM: > 0 late, < 0 early) and the naive forecast's median |error|, all relative; NaN when
// no forecast of the kind was made in the bin.
struct LeadBinMedians {
    double ffm, ffm_signed, naive;
    int64_t forecasts = 0, ffm_made = 0, naive_made = 0;
};
LeadBinMedians lead_bin_medians(std::span<const LeadSample> run, double lo, double hi) {
    std::vector<double> ffm, signed_ffm, naive;
    LeadBinMedians m{};
    for (const auto& s : run) {
        if (s.lead < lo || s.lead >= hi) continue;
        ++m.forecasts;
        if (std::isfinite(s.ffm)) ffm.push_back(std::abs(s.ffm)), signed_ffm.push_back(s.ffm), ++m.ffm_made;
        if (std::isfinite(s.naive)) naive.push_back(std::abs(s.naive)), ++m.naive_made;
    }
    m.ffm = median(ffm), m.ffm_signed = median(signed_ffm), m.naive = median(naive);
    return m;
}

std::optional<double> run_reliable_lead(std::span<const LeadSample> run, double tolerance, bool naive) {
    std::vector<LeadError> le;
    for (const auto& s : run) le.push_back({s.lead, naive ? s.naive : s.ffm});
    return reliable_lead(le, tolerance);
}

double nan_or(const std::optional<double>& v) { return v.value_or(std::numeric_limits<double>::quiet_NaN()); }

// The spread over samples (service/analysis/README.md, "samples"): each run's b before and
// after the peak, b against the axis relative to the failure point, the b trend, each run's
// own Omori fits and forecast errors, and across the runs mean, sd, median and range of each.
json samples_json(std::span<const PrecursorRun> runs, const std::vector<std::vector<Event>>& events, double mc, double bin,
                  const std::string& axis, const std::vector<double>& actuals, const std::vector<double>& origins,
                  const json& b_window_runs, const std::vector<std::map<std::string, std::optional<OmoriFit>>>& fits,
                  const std::vector<std::vector<LeadSample>>& samples) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::span<const double> edges(kBBinEdges);
    const std::size_t nbins = edges.size() - 1, nlead = std::size(kLeadEdges) - 1;
    std::vector<double> b_pre, b_post, b_change, b_slope;
    int64_t slope_negative = 0, slope_significant = 0;
    std::vector<std::vector<double>> bin_b(nbins);
    std::vector<double> pool_x, pool_m;
    std::map<std::string, std::vector<double>> p_of;
    std::vector<std::vector<double>> lead_ffm(nlead), lead_signed(nlead), lead_naive(nlead);
    std::vector<int64_t> lead_better(nlead), lead_compared(nlead);
    const std::size_t ntol = std::size(kTolerances);
    std::vector<std::vector<double>> reliable_ffm(ntol), reliable_naive(ntol);
    std::vector<int64_t> earlier(ntol), tol_compared(ntol);
    json per_run = json::array();
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto& run = *runs[i].bursts;
        json r = {{"run", run.run_id}, {"failure", number(actuals[i])}, {"origin", number(origins[i])}};
        // b before and after the peak, and its change.
        std::vector<double> pre, post, x_rel, m;
        const double scale = actuals[i] - origins[i];
        for (const auto& e : events[i]) {
            if (e.burst->phase == BurstPhase::pre) pre.push_back(e.m);
            if (e.burst->phase == BurstPhase::post) post.push_back(e.m);
            if (scale > 0) {
                x_rel.push_back(((axis == "strain" ? e.burst->strain : e.burst->first_t) - origins[i]) / scale);
                m.push_back(e.m);
            }
        }
        // As in the bins, a run's b needs kBBinMinBursts above Mc: b of a handful is no estimate.
        auto phase_b = [&](const std::vector<double>& mags) -> std::optional<BValue> {
            auto v = aki_utsu_b(mags, mc, bin);
            if (v.n < kBBinMinBursts) return std::nullopt;
            return v;
        };
        const auto bp = phase_b(pre), bq = phase_b(post);
        r["b_pre"] = bp ? b_json(*bp) : json(nullptr);
        r["b_post"] = bq ? b_json(*bq) : json(nullptr);
        const double change = bp && bq ? bq->b - bp->b : nan;
        r["b_change"] = number(change);
        r["b_change_err"] = bp && bq ? number(std::hypot(bp->b_err, bq->b_err)) : json(nullptr);
        b_pre.push_back(bp ? bp->b : nan), b_post.push_back(bq ? bq->b : nan), b_change.push_back(change);
        // The windows' trend on the relative axis: slope × (failure − origin) = db/d(x/x_f).
        const auto& trend = b_window_runs[i]["trend"];
        if (!trend.is_null() && b_window_runs[i]["trend_axis"] == axis && scale > 0) {
            const double slope = trend["slope"].get<double>() * scale, err = trend["slope_err"].get<double>() * scale;
            r["b_slope"] = {{"slope", slope}, {"slope_err", err}, {"windows", trend["windows"]}};
            b_slope.push_back(slope);
            slope_negative += slope < 0;
            slope_significant += slope + 2 * err < 0;
        } else {
            r["b_slope"] = nullptr;
        }
        // b in bins of x / x_f.
        json bins = json::array();
        if (scale > 0) {
            const auto bb = b_in_bins(x_rel, m, edges, mc, bin, kBBinMinBursts);
            for (std::size_t k = 0; k < nbins; ++k) {
                bins.push_back({{"lo", bb[k].lo}, {"hi", number(bb[k].hi)}, {"b", number(bb[k].b.b)},
                                {"b_err", number(bb[k].b.b_err)}, {"n", bb[k].b.n}});
                bin_b[k].push_back(bb[k].b.b);
            }
            pool_x.insert(pool_x.end(), x_rel.begin(), x_rel.end());
            pool_m.insert(pool_m.end(), m.begin(), m.end());
        }
        r["b_bins"] = bins;
        // Omori p of the run's own sequences.
        json om;
        for (const char* kind : kSequenceKinds) {
            const auto& f = fits[i].at(kind);
            om[kind] = p_json(f);
            p_of[kind].push_back(p_value(f));
        }
        r["omori"] = om;
        // Forecast errors against lead, and how early each forecaster stays within a tolerance.
        json lead = json::array();
        for (std::size_t k = 0; k < nlead; ++k) {
            const auto lm = lead_bin_medians(samples[i], kLeadEdges[k], kLeadEdges[k + 1]);
            lead.push_back({{"lead_lo", kLeadEdges[k]}, {"lead_hi", kLeadEdges[k + 1]}, {"forecasts", lm.forecasts},
                            {"ffm", number(lm.ffm)}, {"ffm_signed", number(lm.ffm_signed)}, {"naive", number(lm.naive)}});
            lead_ffm[k].push_back(lm.ffm), lead_signed[k].push_back(lm.ffm_signed), lead_naive[k].push_back(lm.naive);
            if (std::isfinite(lm.ffm) && std::isfinite(lm.naive)) ++lead_compared[k], lead_better[k] += lm.ffm < lm.naive;
        }
        json reliable = json::array();
        for (std::size_t k = 0; k < ntol; ++k) {
            const auto f = run_reliable_lead(samples[i], kTolerances[k], false);
            const auto n = run_reliable_lead(samples[i], kTolerances[k], true);
            reliable.push_back({{"tolerance", kTolerances[k]}, {"ffm", maybe(f)}, {"naive", maybe(n)}});
            reliable_ffm[k].push_back(nan_or(f)), reliable_naive[k].push_back(nan_or(n));
            if (f && n) ++tol_compared[k], earlier[k] += *f > *n;
        }
        r["forecast"] = {{"by_lead", lead}, {"reliable_lead", reliable}};
        per_run.push_back(r);
    }
    json across;
    across["b_pre"] = spread_json(b_pre);
    across["b_post"] = spread_json(b_post);
    across["b_change"] = spread_json(b_change);
    across["b_slope"] = spread_json(b_slope);
    across["b_slope"]["negative"] = slope_negative;
    across["b_slope"]["significant"] = slope_significant;
    json bins = json::array();
    const auto pooled = pool_x.empty() ? std::vector<BBin>{} : b_in_bins(pool_x, pool_m, edges, mc, bin, kBBinMinBursts);
    for (std::size_t k = 0; k < nbins && !pooled.empty(); ++k)
        bins.push_back({{"lo", edges[k]}, {"hi", number(edges[k + 1])}, {"n", pooled[k].b.n}, {"pooled", b_json(pooled[k].b)},
                        {"b", spread_json(bin_b[k])}});
    across["b_bins"] = bins;
    json om;
    for (const char* kind : kSequenceKinds) om[kind] = {{"p", spread_json(p_of[kind])}};
    across["omori"] = om;
    json lead = json::array();
    for (std::size_t k = 0; k < nlead; ++k)
        lead.push_back({{"lead_lo", kLeadEdges[k]}, {"lead_hi", kLeadEdges[k + 1]}, {"ffm", spread_json(lead_ffm[k])},
                        {"ffm_signed", spread_json(lead_signed[k])}, {"naive", spread_json(lead_naive[k])},
                        {"ffm_better", lead_better[k]}, {"compared", lead_compared[k]}});
    json reliable = json::array();
    for (std::size_t k = 0; k < ntol; ++k)
        reliable.push_back({{"tolerance", kTolerances[k]}, {"ffm", spread_json(reliable_ffm[k])},
                            {"naive", spread_json(reliable_naive[k])}, {"ffm_earlier", earlier[k]}, {"compared", tol_compared[k]}});
    across["forecast"] = {{"by_lead", lead}, {"reliable_lead", reliable}};
    json edge_list = json::array();
    for (double e : edges) edge_list.push_back(number(e));
    return {{"axis", axis}, {"b_bin_edges", edge_list}, {"b_min_bursts", kBBinMinBursts}, {"runs", per_run}, {"across", across}};
}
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
    std::vector<RunSequences> run_sequences(runs.size());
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
        auto& mine = run_sequences[i];
        for (auto& q : aftershock_sequences(se, window)) {
            const bool pre = run.bursts[q.main].phase == BurstPhase::pre;
            mine[pre ? "aftershocks_pre" : "aftershocks_post"].push_back(q);
            mine["aftershocks"].push_back(q);
            after.push_back(std::move(q));
        }
        // Control: as many main events drawn at random among the run's bursts (the same
        // windows): the decay a changing background rate alone gives the stack.
        const auto run_mains = std::count_if(se.begin(), se.end(), [](const SequenceEvent& e) { return e.main; });
        std::vector<std::size_t> order(se.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::shuffle(order.begin(), order.end(), rng);
        auto shuffled = se;
        for (auto& e : shuffled) e.main = false;
        for (std::ptrdiff_t k = 0; k < run_mains; ++k) shuffled[order[static_cast<std::size_t>(k)]].main = true;
        for (auto& q : aftershock_sequences(shuffled, window)) {
            mine["aftershocks_control"].push_back(q);
            control.push_back(std::move(q));
        }
        for (auto& q : foreshock_sequences(se, window)) {
            mine["foreshocks"].push_back(q);
            fore.push_back(std::move(q));
        }
        if (run.peak) {
            OmoriSequence q;
            const double tp = static_cast<double>(run.peak->step);
            q.window = tp - run.bursts.front().first_t;
            for (const auto& e : events[i])
                if (e.burst->phase == BurstPhase::pre && e.m >= mc - bin / 1000 && e.burst->last_t < tp)
                    q.tau.push_back(tp - e.burst->last_t);
            if (q.window > 0) {
                mine["before_peak"].push_back(q);
                before_peak.push_back(std::move(q));
            }
        }
    }
    if (!std::isfinite(tau_min) || !(tau_min > 0)) tau_min = 1;
    double peak_window = 0;
    for (const auto& q : before_peak) peak_window = std::max(peak_window, q.window);
    // Each run's own fits, with the pooled fits' bounds on c.
    std::vector<std::map<std::string, std::optional<OmoriFit>>> run_fits(runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i)
        for (const char* kind : kSequenceKinds) {
            const auto it = run_sequences[i].find(kind);
            const bool peak = std::string(kind) == "before_peak";
            run_fits[i][kind] = it == run_sequences[i].end()
                                    ? std::nullopt
                                    : fit_omori(it->second, tau_min / 100, std::max(peak ? peak_window : longest, tau_min));
        }
    auto known = [&](const char* kind) { return runs.size() == 1 ? &run_fits[0][kind] : nullptr; };
    out["omori"] = {{"main", o.main_size ? json{{"size", *o.main_size}} : json{{"magnitude", main_m}}},
                    {"main_events", mains},
                    {"window", o.omori_window ? json(*o.omori_window) : json(nullptr)},
                    {"tau_min", tau_min},
                    {"aftershocks", sequences_json(after, tau_min, std::max(longest, tau_min), known("aftershocks"))},
                    {"foreshocks", sequences_json(fore, tau_min, std::max(longest, tau_min), known("foreshocks"))},
                    {"aftershocks_control", sequences_json(control, tau_min, std::max(longest, tau_min), known("aftershocks_control"))},
                    {"before_peak", before_peak.empty() ? json(nullptr)
                                                        : sequences_json(before_peak, tau_min, std::max(peak_window, tau_min), known("before_peak"))}};
    // Aftershocks of the main events before and after the peak apart (pooled).
    for (const char* phase : {"aftershocks_pre", "aftershocks_post"}) {
        std::vector<OmoriSequence> pooled;
        for (const auto& mine : run_sequences)
            if (auto it = mine.find(phase); it != mine.end()) pooled.insert(pooled.end(), it->second.begin(), it->second.end());
        out["omori"][phase] = sequences_json(pooled, tau_min, std::max(longest, tau_min), known(phase));
    }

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
    std::vector<std::vector<LeadSample>> samples(runs.size());
    std::vector<double> actuals(runs.size(), NAN), origins(runs.size(), NAN);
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
        actuals[ri] = actual, origins[ri] = origin;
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
            const auto m = lead_bin_medians(run_samples, lo, hi);
            count += m.forecasts, ffm_made += m.ffm_made, naive_made += m.naive_made;
            if (m.ffm_made > 0) ffm_runs.push_back(m.ffm);
            if (m.naive_made > 0) naive_runs.push_back(m.naive);
        }
        const auto ffm_spread = sample_spread(ffm_runs), naive_spread = sample_spread(naive_runs);
        const double fm = ffm_spread.mean, fs = ffm_spread.sd, nm = naive_spread.mean, ns = naive_spread.sd;
        by_lead.push_back({{"lead_lo", lo}, {"lead_hi", hi}, {"forecasts", count}, {"ffm_made", ffm_made},
                           {"naive_made", naive_made}, {"ffm_abs_rel_error", number(fm)}, {"ffm_abs_rel_error_sd", number(fs)},
                           {"ffm_runs", ffm_runs.size()}, {"naive_abs_rel_error", number(nm)},
                           {"naive_abs_rel_error_sd", number(ns)}, {"naive_runs", naive_runs.size()}});
    }
    out["forecast"] = {{"axis", axis}, {"rate_window", o.rate_window}, {"fit_points", o.fit_points},
                       {"runs", fruns}, {"by_lead", by_lead}};
    out["samples"] = samples_json(runs, events, mc, bin, axis, actuals, origins, out["b_windows"]["runs"], run_fits, samples);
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
    if (block.is_null() || block[value].is_null()) return "-";
    return fmt(block[value], precision) + " ± " + fmt(block[err], 2);
}
// An Omori parameter: "(at bound)" instead of an error when the fit ended at its bound.
std::string fit_pm(const json& f, const char* value, const char* err, const char* bound) {
    if (f.is_null()) return "-";
    if (f.value(bound, false)) return fmt(f[value]) + " (at bound)";
    return pm(f, value, err);
}
// A spread over runs: "mean ± sd [min – max]" (just the value with one run, "-" with none).
std::string spread_text(const json& sp, int precision = 3) {
    if (sp.is_null() || sp["runs"] == 0) return "-";
    if (sp["runs"] == 1) return fmt(sp["mean"], precision);
    return fmt(sp["mean"], precision) + " ± " + fmt(sp["sd"], 2) + " [" + fmt(sp["min"], precision) + " – " +
           fmt(sp["max"], precision) + "]";
}
std::string bin_label(const json& b) {
    return b["hi"].is_null() ? "≥ " + fmt(b["lo"]) : fmt(b["lo"]) + "–" + fmt(b["hi"]);
}
std::string run_p(const json& f) { return f.is_null() ? "-" : fit_pm(f, "p", "p_err", "p_at_bound"); }
const json* tolerance_row(const json& rows, double tolerance) {
    for (const auto& r : rows)
        if (std::abs(r["tolerance"].get<double>() - tolerance) < 1e-12) return &r;
    return nullptr;
}
constexpr const char* kAcrossKinds[] = {"aftershocks_pre", "aftershocks_post", "aftershocks_control", "foreshocks", "before_peak"};

std::string samples_text(const json& sm) {
    std::ostringstream s;
    const auto& ac = sm["across"];
    const auto runs = sm["runs"].size();
    const std::string x = sm["axis"] == "strain" ? "ε/ε_c" : "t/t_f";
    s << "over " << runs << " run(s), mean ± sd [min – max] of the runs' own values:\n";
    s << "  b pre " << spread_text(ac["b_pre"]) << ", post " << spread_text(ac["b_post"]) << ", post − pre "
      << spread_text(ac["b_change"]) << "\n";
    s << "  db/d(" << x << ") pre " << spread_text(ac["b_slope"]) << " (" << ac["b_slope"]["negative"] << " of "
      << ac["b_slope"]["runs"] << " negative, " << ac["b_slope"]["significant"] << " below 0 by 2σ)\n";
    for (const auto& b : ac["b_bins"])
        s << "  b at " << x << " " << bin_label(b) << ": pooled " << pm(b["pooled"], "b", "b_err") << " (n = " << b["n"]
          << "), runs " << spread_text(b["b"]) << " (" << b["b"]["runs"] << ")\n";
    for (const char* k : kAcrossKinds)
        s << "  p " << k << ": " << spread_text(ac["omori"][k]["p"]) << " (" << ac["omori"][k]["p"]["runs"] << " fits)\n";
    for (const auto& b : ac["forecast"]["by_lead"]) {
        if (b["ffm"]["runs"] == 0 && b["naive"]["runs"] == 0) continue;
        s << "  lead " << fmt(b["lead_lo"]) << "-" << fmt(b["lead_hi"]) << ": median |error| FFM " << spread_text(b["ffm"])
          << " (signed " << spread_text(b["ffm_signed"]) << "), naive " << spread_text(b["naive"]) << "; FFM better in "
          << b["ffm_better"] << " of " << b["compared"] << "\n";
    }
    for (const auto& t : ac["forecast"]["reliable_lead"])
        s << "  stays within " << fmt(t["tolerance"]) << " from lead: FFM " << spread_text(t["ffm"]) << ", naive "
          << spread_text(t["naive"]) << "; FFM earlier in " << t["ffm_earlier"] << " of " << t["compared"] << "\n";
    return s.str();
}

std::string samples_markdown(const json& sm) {
    std::ostringstream s;
    const auto& ac = sm["across"];
    const std::string x = sm["axis"] == "strain" ? "ε/ε_c" : "t/t_f";
    s << "| run | failure | b pre | b post | db/d(" << x << ") pre | p aftershocks (pre-peak mains) | p aftershocks (post-peak mains) "
         "| p foreshocks | p before the peak | lead within 10 %: FFM | naive |\n"
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : sm["runs"]) {
        const auto* t = tolerance_row(r["forecast"]["reliable_lead"], 0.1);
        s << "| " << r["run"] << " | " << fmt(r["failure"], 4) << " | " << pm(r["b_pre"], "b", "b_err") << " | "
          << pm(r["b_post"], "b", "b_err") << " | " << pm(r["b_slope"], "slope", "slope_err") << " | "
          << run_p(r["omori"]["aftershocks_pre"]) << " | " << run_p(r["omori"]["aftershocks_post"]) << " | "
          << run_p(r["omori"]["foreshocks"]) << " | " << run_p(r["omori"]["before_peak"]) << " | "
          << (t ? fmt((*t)["ffm"]) : "-") << " | " << (t ? fmt((*t)["naive"]) : "-") << " |\n";
    }
    s << "\n| over the runs | mean ± sd [min – max] | median | runs |\n| --- | --- | --- | --- |\n";
    auto row = [&](const std::string& name, const json& sp) {
        s << "| " << name << " | " << spread_text(sp) << " | " << fmt(sp["median"]) << " | " << sp["runs"] << " |\n";
    };
    row("b pre", ac["b_pre"]);
    row("b post", ac["b_post"]);
    row("b post − b pre", ac["b_change"]);
    row("db/d(" + x + ") pre (" + std::to_string(ac["b_slope"]["negative"].get<int64_t>()) + " negative, " +
            std::to_string(ac["b_slope"]["significant"].get<int64_t>()) + " by 2σ)",
        ac["b_slope"]);
    for (const char* k : kAcrossKinds) row(std::string("p ") + k, ac["omori"][k]["p"]);
    s << "\n| " << x << " | bursts ≥ Mc | b pooled | b over runs: mean ± sd [min – max] | runs |\n| --- | --- | --- | --- | --- |\n";
    for (const auto& b : ac["b_bins"])
        s << "| " << bin_label(b) << " | " << b["n"] << " | " << pm(b["pooled"], "b", "b_err") << " | " << spread_text(b["b"])
          << " | " << b["b"]["runs"] << " |\n";
    s << "\n| lead (fraction of the failure point) | FFM median abs. rel. error over runs | median | FFM signed | naive | median "
         "| FFM better |\n| --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& b : ac["forecast"]["by_lead"]) {
        if (b["ffm"]["runs"] == 0 && b["naive"]["runs"] == 0) continue;
        s << "| " << fmt(b["lead_lo"]) << "–" << fmt(b["lead_hi"]) << " | " << spread_text(b["ffm"]) << " | "
          << fmt(b["ffm"]["median"]) << " | " << spread_text(b["ffm_signed"]) << " | " << spread_text(b["naive"]) << " | "
          << fmt(b["naive"]["median"]) << " | " << b["ffm_better"] << " of " << b["compared"] << " |\n";
    }
    s << "\n| stays within | from lead, FFM | median | naive | median | FFM earlier |\n| --- | --- | --- | --- | --- | --- |\n";
    for (const auto& t : ac["forecast"]["reliable_lead"])
        s << "| " << fmt(t["tolerance"]) << " | " << spread_text(t["ffm"]) << " | " << fmt(t["ffm"]["median"]) << " | "
          << spread_text(t["naive"]) << " | " << fmt(t["naive"]["median"]) << " | " << t["ffm_earlier"] << " of " << t["compared"]
          << " |\n";
    return s.str();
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
    for (const char* k : {"aftershocks", "aftershocks_pre", "aftershocks_post", "aftershocks_control", "foreshocks", "before_peak"}) {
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
    if (a.contains("samples")) s << samples_text(a["samples"]);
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
    for (const char* k : {"aftershocks", "aftershocks_pre", "aftershocks_post", "aftershocks_control", "foreshocks", "before_peak"}) {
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
    if (a.contains("samples")) s << "\n" << samples_markdown(a["samples"]);
    return s.str();
}

}  // namespace rockdem::analysis
