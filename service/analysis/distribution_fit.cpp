#include "analysis/distribution_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "analysis/cutoff_power_law.hpp"
#include "analysis/likelihood_ratio.hpp"
#include "analysis/log_bins.hpp"
#include "analysis/log_normal.hpp"

namespace rockdem::analysis {

namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Per-cell log-densities of the three forms on the same tail, for the ratio tests.
std::vector<double> pure_log_pdf(const TailCells& c, double alpha) {
    const double lz = power_law_log_normaliser(alpha, c.xmin, c.discrete);
    std::vector<double> out(c.log_x.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = -alpha * c.log_x[k] - lz;
    return out;
}
std::vector<double> cutoff_log_pdfs(const TailCells& c, const CutoffModel& m) {
    const double lz = cutoff_log_normaliser(m, c.xmin, c.discrete);
    std::vector<double> out(c.log_x.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = cutoff_log_pdf(m, c.log_x[k], lz);
    return out;
}

json ratio_json(const char* a, const char* b, const LikelihoodRatio& r) {
    return {{"a", a}, {"b", b}, {"R", r.R}, {"R_normalized", r.R_normalized}, {"p", r.p}, {"nested", r.nested}};
}

struct Spread {
    double sd = NAN, lo = NAN, hi = NAN;
};
Spread spread(std::vector<double> v) {
    Spread s;
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.size() < 2) return s;
    double mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    std::sort(v.begin(), v.end());
    auto q = [&](double f) {
        double pos = f * static_cast<double>(v.size() - 1);
        std::size_t i = static_cast<std::size_t>(pos);
        double frac = pos - static_cast<double>(i);
        return i + 1 < v.size() ? v[i] * (1 - frac) + v[i + 1] * frac : v[i];
    };
    s.lo = q(0.15865), s.hi = q(0.84135);
    return s;
}

// Bootstrap replicates of the tail: whole-sample multinomial, or whole runs.
class Resampler {
public:
    Resampler(const TailCells& cells, std::span<const double> values, std::span<const int> group, int groups,
              uint64_t seed)
        : cells_(cells), rng_(seed) {
        if (groups >= 2 && !group.empty()) {
            std::vector<std::vector<double>> by_group(groups);
            for (std::size_t k = 0; k < values.size(); ++k) by_group[group[k]].push_back(values[k]);
            for (auto& g : by_group) {
                double below = 0;
                counts_.push_back(cell_counts(cells, g, below));
                below_.push_back(below);
            }
        }
    }
    TailCells next() {
        if (counts_.empty()) return resample(cells_, rng_);
        TailCells r = cells_;
        std::fill(r.weight.begin(), r.weight.end(), 0.0);
        r.below = 0;
        std::uniform_int_distribution<std::size_t> pick(0, counts_.size() - 1);
        for (std::size_t g = 0; g < counts_.size(); ++g) {
            std::size_t j = pick(rng_);
            for (std::size_t k = 0; k < r.weight.size(); ++k) r.weight[k] += counts_[j][k];
            r.below += below_[j];
        }
        return r;
    }

private:
    const TailCells& cells_;
    std::mt19937_64 rng_;
    std::vector<std::vector<double>> counts_;
    std::vector<double> below_;
};

}  // namespace

json unreliable_reasons(const PowerLawFit& pl, const TailCells& cells, const CutoffFit& fit) {
    // docs/model.md §8.5: too few values, too little range, or a cutoff form that degenerated.
    json reasons = json::array();
    auto text = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g", v);
        return std::string(buf);
    };
    if (pl.n < kReliableMinTail)
        reasons.push_back("only " + std::to_string(pl.n) + " values in the fitted tail (fewer than " +
                          std::to_string(kReliableMinTail) + ")");
    if (cells.max_x < kReliableMinSpan * pl.xmin)
        reasons.push_back("the tail spans less than a decade (max/xmin = " + text(cells.max_x / pl.xmin) + ")");
    const double cutoff = std::exp(fit.model.log_cutoff);
    bool cutoff_low = cutoff < pl.xmin;
    for (const auto& h : fit.at_bound)
        if (h.parameter == "cutoff" && !h.upper) cutoff_low = true;
    if (cutoff_low) reasons.push_back("the cutoff (" + text(cutoff) + ") lies below xmin (" + text(pl.xmin) + ")");
    else if (cutoff < kReliableMinSpan * pl.xmin)
        reasons.push_back("the cutoff (" + text(cutoff) + ") lies inside the fitted range less than a decade above xmin (" +
                          text(pl.xmin) + "): no power-law regime before it");
    // A shape at the lower edge of its search box is a degenerate form: (x/x*)^c ≈ 1 + c ln(x/x*)
    // trades c against the exponent, so the exponent is conditional on the bound. At the upper
    // edge (c = 5, a hard edge) the exponent is set by the body below x* and stands (on draws of
    // the paper's τ = 2.22, Δ* = 1200, c = 1.5 with n = 3000–20000 the fit mostly ends at c = 5
    // with τ within its interval); the bound is marked, and a hard edge close above xmin is
    // caught by the cutoff rule above.
    for (const auto& h : fit.at_bound)
        if (h.parameter == "shape" && !h.upper)
            reasons.push_back("the shape (" + text(fit.model.shape) +
                              ") sits at the lower bound of its search box [0.1, 5]: it trades against the exponent");
    return reasons;
}

json analyse_distribution(std::span<const double> values, std::span<const int> group, int groups,
                          const DistributionOptions& opt) {
    json out;
    out["n"] = values.size();
    out["discrete"] = opt.discrete;
    out["bins"] = json::array();
    for (const auto& b : log_density(values, opt.discrete, opt.bins_per_decade))
        out["bins"].push_back({{"x", b.x}, {"p", b.p}, {"count", b.count}});
    out["fit"] = nullptr;
    out["power_law"] = nullptr;
    out["truncated_power_law"] = nullptr;
    out["lognormal"] = nullptr;
    out["comparisons"] = json::array();
    out["exponent_vs_xmin"] = json::array();
    if (static_cast<int64_t>(values.size()) < std::max<int64_t>(2, opt.scan.min_tail)) {
        out["note"] = "fewer than " + std::to_string(opt.scan.min_tail) + " values: no fit";
        return out;
    }

    SortedSample sample(std::vector<double>(values.begin(), values.end()), opt.discrete);
    if (!(sample.values().front() < sample.values().back())) {
        out["note"] = "all values are equal: no fit";
        return out;
    }
    XminScan scan = scan_xmin(sample, opt.scan);
    for (const auto& c : scan.candidates)
        out["exponent_vs_xmin"].push_back({{"xmin", c.xmin}, {"alpha", c.alpha}, {"sigma", c.sigma}, {"n", c.n}, {"D", c.D}});
    const PowerLawFit& pl = scan.best;
    const TailCells cells = make_tail_cells(sample, pl.xmin, opt.max_cells);

    CutoffModel start{pl.alpha, std::log(cells.max_x), 1.0};
    CutoffFit paper_form = fit_cutoff_power_law(cells, {.free_shape = true, .start = start});
    CutoffFit truncated = fit_cutoff_power_law(cells, {.free_shape = false, .start = start});
    const LogNormalFit lognormal = fit_log_normal(cells);

    // Bootstrap with xmin fixed; every replicate starts from the point estimates.
    std::vector<double> b_alpha, b_a, b_cut, b_shape, b_ta, b_tlambda;
    if (opt.bootstrap > 0) {
        Resampler rs(cells, values, group, groups, opt.seed);
        for (int r = 0; r < opt.bootstrap; ++r) {
            TailCells rep = rs.next();
            const double n = rep.n();
            if (n < 2) continue;
            double log_sum = 0;
            for (std::size_t k = 0; k < rep.log_x.size(); ++k) log_sum += rep.weight[k] * rep.log_x[k];
            b_alpha.push_back(power_law_alpha(n, log_sum, rep.xmin, rep.discrete));
            // A replicate's optimum lies within its error of the point estimate: a small
            // simplex, a tolerance ≪ the bootstrap spread and no restart suffice.
            auto s = fit_cutoff_power_law(rep, {.free_shape = true, .start = paper_form.model, .x_tolerance = 2e-4,
                                                .initial_step = 0.05, .restart = false});
            b_a.push_back(s.model.exponent);
            b_cut.push_back(std::exp(s.model.log_cutoff));
            b_shape.push_back(s.model.shape);
            auto t = fit_cutoff_power_law(rep, {.free_shape = false, .start = truncated.model, .x_tolerance = 2e-4,
                                                .initial_step = 0.05, .restart = false});
            b_ta.push_back(t.model.exponent);
            b_tlambda.push_back(std::exp(-t.model.log_cutoff));
        }
    }
    const Spread e_alpha = spread(b_alpha), e_a = spread(b_a), e_cut = spread(b_cut), e_shape = spread(b_shape),
                 e_ta = spread(b_ta), e_tl = spread(b_tlambda);
    // The profile-likelihood 95 % interval of the exponent (first probe at the bootstrap error).
    const ProfileInterval profile = profile_exponent_interval(cells, paper_form, kProfileDrop95, e_a.sd);

    out["fit"] = {{"form", "x^-exponent exp(-(x/cutoff)^shape)"},
                  {"exponent", paper_form.model.exponent},
                  {"exponent_err", finite_or_null(e_a.sd)},
                  {"exponent_ci68", {finite_or_null(e_a.lo), finite_or_null(e_a.hi)}},
                  {"exponent_profile_ci95", {finite_or_null(profile.lo), finite_or_null(profile.hi)}},
                  {"profile_drop", profile.drop},
                  {"cutoff", std::exp(paper_form.model.log_cutoff)},
                  {"cutoff_err", finite_or_null(e_cut.sd)},
                  {"cutoff_ci68", {finite_or_null(e_cut.lo), finite_or_null(e_cut.hi)}},
                  {"cutoff_at_bound", paper_form.cutoff_at_bound},
                  {"shape_at_bound", hits_parameter(paper_form.at_bound, "shape")},
                  {"at_bound", bound_hits_json(paper_form.at_bound)},
                  {"shape", paper_form.model.shape},
                  {"shape_err", finite_or_null(e_shape.sd)},
                  {"shape_ci68", {finite_or_null(e_shape.lo), finite_or_null(e_shape.hi)}},
                  {"xmin", pl.xmin},
                  {"n", pl.n},
                  {"discrete", opt.discrete},
                  {"log_likelihood", paper_form.log_likelihood},
                  {"converged", paper_form.converged},
                  {"bootstrap", static_cast<int>(b_a.size())},
                  {"bootstrap_unit", groups >= 2 && !group.empty() ? "run" : "burst"}};
    const auto reasons = unreliable_reasons(pl, cells, paper_form);
    out["fit"]["reliable"] = reasons.empty();
    out["fit"]["unreliable"] = reasons;
    out["power_law"] = {{"alpha", pl.alpha},
                        {"sigma", pl.sigma},
                        {"alpha_err_bootstrap", finite_or_null(e_alpha.sd)},
                        {"xmin", pl.xmin},
                        {"D", pl.D},
                        {"n", pl.n},
                        {"log_likelihood", pl.log_likelihood}};
    out["truncated_power_law"] = {{"alpha", truncated.model.exponent},
                                  {"alpha_err", finite_or_null(e_ta.sd)},
                                  {"Lambda", std::exp(-truncated.model.log_cutoff)},
                                  {"Lambda_err", finite_or_null(e_tl.sd)},
                                  {"cutoff_at_bound", truncated.cutoff_at_bound},
                                  {"at_bound", bound_hits_json(truncated.at_bound)},
                                  {"xmin", pl.xmin},
                                  {"n", pl.n},
                                  {"log_likelihood", truncated.log_likelihood}};
    out["lognormal"] = {{"mu", lognormal.model.mu},
                        {"sigma", lognormal.model.sigma},
                        {"at_bound", bound_hits_json(lognormal.at_bound)},
                        {"xmin", pl.xmin},
                        {"n", pl.n},
                        {"log_likelihood", lognormal.log_likelihood},
                        {"converged", lognormal.converged}};

    const auto lp = pure_log_pdf(cells, pl.alpha);
    const auto lt = cutoff_log_pdfs(cells, truncated.model);
    const auto ls = cutoff_log_pdfs(cells, paper_form.model);
    out["comparisons"].push_back(ratio_json("power_law", "truncated_power_law", likelihood_ratio(lp, lt, cells.weight, true, 1)));
    out["comparisons"].push_back(ratio_json("power_law", "stretched_cutoff", likelihood_ratio(lp, ls, cells.weight, true, 2)));
    out["comparisons"].push_back(
        ratio_json("truncated_power_law", "stretched_cutoff", likelihood_ratio(lt, ls, cells.weight, true, 1)));
    // The log-normal is not nested in any of them: Vuong's p (R < 0 favours the log-normal).
    const auto ll = log_normal_log_pdfs(cells, lognormal.model);
    out["comparisons"].push_back(ratio_json("power_law", "lognormal", likelihood_ratio(lp, ll, cells.weight, false)));
    out["comparisons"].push_back(
        ratio_json("truncated_power_law", "lognormal", likelihood_ratio(lt, ll, cells.weight, false)));
    out["comparisons"].push_back(ratio_json("stretched_cutoff", "lognormal", likelihood_ratio(ls, ll, cells.weight, false)));
    return out;
}

}  // namespace rockdem::analysis
