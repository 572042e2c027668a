#include "analysis/finite_size_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "analysis/distribution_fit.hpp"
#include "analysis/log_bins.hpp"
#include "analysis/nelder_mead.hpp"
#include "analysis/power_law.hpp"

namespace rockdem::analysis {

namespace {

using json = nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Points of curve `g` within the range of curve `h`: adds each one's weighted squared
// difference to `sum` and returns how many there were.
int64_t overlap(const CollapseCurve& g, const CollapseCurve& h, double tau, double d, double& sum) {
    const double shift_g = d * std::log(g.n), shift_h = d * std::log(h.n);
    const std::size_t m = h.log_size.size();
    if (m < 2) return 0;
    const double u_lo = h.log_size.front() - shift_h, u_hi = h.log_size.back() - shift_h;
    int64_t used = 0;
    for (std::size_t i = 0; i < g.log_size.size(); ++i) {
        const double u = g.log_size[i] - shift_g;
        if (u < u_lo || u > u_hi) continue;
        // Segment [j, j+1] of h holding u (h's u are ascending: ln Δ ascending, one shift).
        auto it = std::upper_bound(h.log_size.begin(), h.log_size.end(), u + shift_h);
        std::size_t j = std::min<std::size_t>(static_cast<std::size_t>(it - h.log_size.begin()), m - 1);
        if (j > 0) --j;
        const double u0 = h.log_size[j] - shift_h, u1 = h.log_size[j + 1] - shift_h;
        const double w = u1 > u0 ? (u - u0) / (u1 - u0) : 0;
        const double v0 = h.log_p[j] + tau * h.log_size[j], v1 = h.log_p[j + 1] + tau * h.log_size[j + 1];
        const double vh = v0 + w * (v1 - v0);
        const double var_h = (1 - w) / h.count[j] + w / h.count[j + 1];
        const double vg = g.log_p[i] + tau * g.log_size[i];
        sum += (vg - vh) * (vg - vh) / (1 / g.count[i] + var_h);
        ++used;
    }
    return used;
}

struct Collapse {
    double tau = NAN, d = NAN, quality = NAN;
    bool converged = false;
};

// Minimises Q: on the grid (when `start` is none), then by Nelder–Mead from the best point.
Collapse minimise(std::span<const CollapseCurve> curves, const CollapseOptions& opt, std::optional<Collapse> start) {
    Collapse best;
    if (start) {
        best = *start;
        best.quality = collapse_quality(curves, best.tau, best.d);  // of these curves, not the start's
    } else {
        best.quality = kInf;
        for (double tau = opt.tau_lo; tau <= opt.tau_hi + 1e-9; tau += opt.tau_step)
            for (double d = opt.d_lo; d <= opt.d_hi + 1e-9; d += opt.d_step) {
                const double q = collapse_quality(curves, tau, d);
                if (q < best.quality) best = {tau, d, q, false};
            }
        if (!std::isfinite(best.quality))
            throw std::invalid_argument("scaling: the N groups' densities never overlap on the grid of D");
    }
    Eigen::VectorXd x0(2);
    x0 << best.tau, best.d;
    auto r = nelder_mead([&](const Eigen::VectorXd& x) { return collapse_quality(curves, x[0], x[1]); }, x0,
                         {.initial_step = std::max(opt.tau_step, opt.d_step), .f_tolerance = 1e-10, .x_tolerance = 1e-6});
    if (r.value <= best.quality) best = {r.x[0], r.x[1], r.value, r.converged};
    return best;
}

struct Group {
    int64_t n = 0;
    std::vector<std::size_t> runs;  ///< indices into the runs
};

// The density curve of a group from the runs `pick` (indices into runs, repeats allowed).
CollapseCurve curve_of(std::span<const ScalingRun> runs, std::span<const std::size_t> pick, const CollapseOptions& opt,
                       std::vector<DensityPoint>* density = nullptr) {
    std::vector<double> sizes;
    double particles = 0;
    for (std::size_t k : pick) {
        sizes.insert(sizes.end(), runs[k].pre_sizes.begin(), runs[k].pre_sizes.end());
        particles += runs[k].particles;
    }
    CollapseCurve c;
    c.n = particles / static_cast<double>(pick.size());
    if (sizes.empty()) return c;
    auto points = log_density(sizes, true, opt.bins_per_decade);
    for (const auto& p : points) {
        if (p.x < opt.xmin || p.count < opt.min_bin_count) continue;
        c.log_size.push_back(std::log(p.x));
        c.log_p.push_back(std::log(p.p));
        c.count.push_back(static_cast<double>(p.count));
    }
    if (density) *density = std::move(points);
    return c;
}

json mean_sd(const std::vector<double>& v) {
    if (v.empty()) return {{"mean", nullptr}, {"sd", nullptr}, {"n", 0}};
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    json sd = v.size() > 1 ? json(std::sqrt(s / static_cast<double>(v.size() - 1))) : json(nullptr);
    return {{"mean", m}, {"sd", sd}, {"n", v.size()}};
}

// Least squares of ln y on ln x: slope and its standard error (null with two points).
json power_fit(const std::vector<double>& x, const std::vector<double>& y) {
    std::vector<double> lx, ly;
    for (std::size_t k = 0; k < x.size(); ++k)
        if (x[k] > 0 && y[k] > 0) lx.push_back(std::log(x[k])), ly.push_back(std::log(y[k]));
    const std::size_t n = lx.size();
    if (n < 2) return {{"exponent", nullptr}, {"exponent_err", nullptr}, {"amplitude", nullptr}, {"points", n}};
    const double mx = std::accumulate(lx.begin(), lx.end(), 0.0) / n, my = std::accumulate(ly.begin(), ly.end(), 0.0) / n;
    double sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < n; ++k) sxx += (lx[k] - mx) * (lx[k] - mx), sxy += (lx[k] - mx) * (ly[k] - my);
    const double slope = sxy / sxx, icpt = my - slope * mx;
    json err = nullptr;
    if (n > 2) {
        double rss = 0;
        for (std::size_t k = 0; k < n; ++k) rss += std::pow(ly[k] - icpt - slope * lx[k], 2);
        err = std::sqrt(rss / static_cast<double>(n - 2) / sxx);
    }
    return {{"exponent", slope}, {"exponent_err", err}, {"amplitude", std::exp(icpt)}, {"points", n}};
}

json power_laws_from(const std::vector<double>& sizes) {
    json out = json::array();
    if (sizes.empty()) return out;
    const SortedSample s(sizes, true);
    for (double xmin : {2.0, 3.0, 5.0}) {
        const std::size_t tail = s.size() - s.lower(xmin);
        if (tail < 2) {
            out.push_back({{"xmin", xmin}, {"alpha", nullptr}, {"sigma", nullptr}, {"n", tail}});
            continue;
        }
        const auto f = fit_power_law(s, xmin);
        out.push_back({{"xmin", xmin}, {"alpha", f.alpha}, {"sigma", f.sigma}, {"n", f.n}, {"D", f.D}});
    }
    return out;
}

// The paper's form on the group's pooled pre-peak sizes (the stats answer's "fit" block, KS xmin).
json paper_form(const std::vector<double>& sizes, const std::vector<int>& run_of, int runs, const CollapseOptions& opt) {
    DistributionOptions d;
    d.discrete = true;
    d.bootstrap = 0;
    d.seed = opt.seed;
    d.bins_per_decade = opt.bins_per_decade;
    const auto block = analyse_distribution(sizes, runs > 1 ? std::span<const int>(run_of) : std::span<const int>{}, runs, d);
    const auto& fit = block["fit"];
    if (fit.is_null()) return nullptr;
    json out;
    for (const char* key : {"exponent", "cutoff", "shape", "xmin", "n", "cutoff_at_bound", "reliable"})
        if (fit.contains(key)) out[key] = fit[key];
    return out;
}

}  // namespace

double collapse_quality(std::span<const CollapseCurve> curves, double tau, double d) {
    if (!std::isfinite(tau) || !std::isfinite(d)) return kInf;
    const std::size_t n = curves.size();
    double sum = 0;
    int64_t used = 0;
    std::vector<int64_t> pair(n * n, 0);
    for (std::size_t g = 0; g < n; ++g)
        for (std::size_t h = 0; h < n; ++h)
            if (g != h) used += pair[g * n + h] = overlap(curves[g], curves[h], tau, d, sum);
    // Curves come in ascending N: neighbours must overlap, or Q could be lowered by pushing
    // the curves apart until nothing is compared.
    for (std::size_t g = 0; g + 1 < n; ++g)
        if (pair[g * n + g + 1] + pair[(g + 1) * n + g] < 2) return kInf;
    return used > 0 ? sum / static_cast<double>(used) : kInf;
}

json finite_size_scaling(std::span<const ScalingRun> runs, const CollapseOptions& opt) {
    std::map<int64_t, Group> by_n;
    for (std::size_t k = 0; k < runs.size(); ++k) {
        auto& g = by_n[runs[k].group_n];
        g.n = runs[k].group_n;
        g.runs.push_back(k);
    }
    if (by_n.size() < 2)
        throw std::invalid_argument("scaling: the runs have " + std::to_string(by_n.size()) +
                                    " particle count(s); a collapse needs runs of at least two different N");
    std::vector<Group> groups;
    for (auto& [n, g] : by_n) groups.push_back(std::move(g));

    std::vector<CollapseCurve> curves;
    std::vector<std::vector<DensityPoint>> densities(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
        curves.push_back(curve_of(runs, groups[g].runs, opt, &densities[g]));
        if (curves.back().log_size.size() < 2)
            throw std::invalid_argument("scaling: the runs of N = " + std::to_string(groups[g].n) +
                                        " have fewer than two density bins of pre-peak sizes ≥ " +
                                        std::to_string(static_cast<int>(opt.xmin)) + " with ≥ " +
                                        std::to_string(opt.min_bin_count) + " bursts");
    }
    // Ordered by N for the neighbour test; groups are keyed by the configured N, curves carry
    // the mean actual N, which need not be in the same order.
    std::vector<std::size_t> order(groups.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return curves[a].n < curves[b].n; });
    auto sorted_curves = [&](const std::vector<CollapseCurve>& c) {
        std::vector<CollapseCurve> s;
        for (auto k : order) s.push_back(c[k]);
        return s;
    };
    const Collapse best = minimise(sorted_curves(curves), opt, std::nullopt);

    // Bootstrap: whole runs drawn with replacement within each N group; with a single run in
    // some group its bursts are drawn instead (there is no spread of runs to draw from).
    bool by_run = true;
    for (const auto& g : groups) by_run = by_run && g.runs.size() >= 2;
    std::vector<double> taus, ds;
    std::mt19937_64 rng(opt.seed * 7919u + 17u);
    std::vector<ScalingRun> resampled_bursts;  // burst bootstrap: one pseudo-run per group
    for (int b = 0; b < opt.bootstrap; ++b) {
        std::vector<CollapseCurve> rc;
        bool ok = true;
        for (std::size_t g = 0; g < groups.size() && ok; ++g) {
            const auto& members = groups[g].runs;
            if (by_run) {
                std::uniform_int_distribution<std::size_t> pick(0, members.size() - 1);
                std::vector<std::size_t> drawn(members.size());
                for (auto& k : drawn) k = members[pick(rng)];
                rc.push_back(curve_of(runs, drawn, opt));
            } else {
                ScalingRun pooled;
                std::vector<double> all;
                for (auto k : members) {
                    all.insert(all.end(), runs[k].pre_sizes.begin(), runs[k].pre_sizes.end());
                    pooled.particles += runs[k].particles / static_cast<double>(members.size());
                }
                std::uniform_int_distribution<std::size_t> pick(0, all.size() - 1);
                pooled.pre_sizes.resize(all.size());
                for (auto& v : pooled.pre_sizes) v = all[pick(rng)];
                const std::size_t only[] = {0};
                rc.push_back(curve_of(std::span<const ScalingRun>(&pooled, 1), only, opt));
            }
            ok = rc.back().log_size.size() >= 2;
        }
        if (!ok) continue;
        // Each replicate is minimised afresh (grid, then Nelder–Mead): Q is rugged in D (points
        // enter and leave the overlaps), and a search started at the point estimate stays in
        // its basin, which shrank the spread well below the scatter between catalogues.
        try {
            const auto sc = sorted_curves(rc);
            auto r = minimise(sc, opt, std::nullopt);
            if (const auto local = minimise(sc, opt, best); local.quality < r.quality) r = local;
            if (std::isfinite(r.quality)) taus.push_back(r.tau), ds.push_back(r.d);
        } catch (const std::invalid_argument&) {
        }
    }
    auto spread = [](std::vector<double> v) -> std::pair<json, json> {
        if (v.size() < 2) return {nullptr, nullptr};
        const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
        double s = 0;
        for (double x : v) s += (x - m) * (x - m);
        std::sort(v.begin(), v.end());
        auto q = [&](double f) { return v[static_cast<std::size_t>(std::lround(f * static_cast<double>(v.size() - 1)))]; };
        return {std::sqrt(s / static_cast<double>(v.size() - 1)), json::array({q(0.16), q(0.84)})};
    };
    const auto [tau_err, tau_ci] = spread(taus);
    const auto [d_err, d_ci] = spread(ds);

    json out;
    out["tau"] = best.tau;
    out["tau_err"] = tau_err;
    out["tau_ci68"] = tau_ci;
    out["D"] = best.d;
    out["D_err"] = d_err;
    out["D_ci68"] = d_ci;
    out["quality"] = number_or_null(best.quality);
    out["converged"] = best.converged;
    out["bootstrap"] = opt.bootstrap;
    out["bootstrap_used"] = taus.size();
    out["bootstrap_unit"] = by_run ? "run" : "burst";
    out["xmin"] = opt.xmin;
    out["min_bin_count"] = opt.min_bin_count;
    out["bins_per_decade"] = opt.bins_per_decade;

    std::vector<double> ns, all_counts, pre_counts, cutoff_ns, cutoffs;
    out["groups"] = json::array();
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const auto& G = groups[g];
        std::vector<double> sizes, bursts, pre_bursts, onset, eps, sig;
        std::vector<int> run_of;
        json ids = json::array();
        int64_t post_b = 0, all_b = 0, post_k = 0, all_k = 0;
        for (std::size_t r = 0; r < G.runs.size(); ++r) {
            const auto& R = runs[G.runs[r]];
            ids.push_back(R.run_id);
            sizes.insert(sizes.end(), R.pre_sizes.begin(), R.pre_sizes.end());
            run_of.insert(run_of.end(), R.pre_sizes.size(), static_cast<int>(r));
            bursts.push_back(static_cast<double>(R.bursts));
            pre_bursts.push_back(static_cast<double>(R.pre_sizes.size()));
            post_b += R.post_bursts, all_b += R.bursts, post_k += R.post_breaks, all_k += R.breaks;
            if (R.onset_strain) onset.push_back(*R.onset_strain);
            if (R.peak_strain) eps.push_back(*R.peak_strain);
            if (R.peak_stress) sig.push_back(*R.peak_stress);
        }
        json points = json::array();
        const double shift = std::pow(curves[g].n, best.d);
        for (const auto& p : densities[g]) {
            if (p.x < opt.xmin || p.count < opt.min_bin_count) continue;
            points.push_back({{"size", p.x}, {"p", p.p}, {"count", p.count}, {"x", p.x / shift},
                              {"y", std::pow(p.x, best.tau) * p.p}});
        }
        const auto bm = mean_sd(bursts), pm = mean_sd(pre_bursts);
        const json form = paper_form(sizes, run_of, static_cast<int>(G.runs.size()), opt);
        if (!form.is_null() && form["cutoff"].is_number() && !form.value("cutoff_at_bound", false))
            cutoff_ns.push_back(curves[g].n), cutoffs.push_back(form["cutoff"].get<double>());
        ns.push_back(curves[g].n);
        all_counts.push_back(bm["mean"].get<double>());
        pre_counts.push_back(pm["mean"].get<double>());
        out["groups"].push_back({{"n", G.n},
                                 {"particles", curves[g].n},
                                 {"runs", ids},
                                 {"bursts", bm},
                                 {"pre_bursts", pm},
                                 {"post_burst_share", all_b > 0 ? json(static_cast<double>(post_b) / all_b) : json(nullptr)},
                                 {"post_break_share", all_k > 0 ? json(static_cast<double>(post_k) / all_k) : json(nullptr)},
                                 {"onset_strain", mean_sd(onset)},
                                 {"peak_strain", mean_sd(eps)},
                                 {"peak_stress", mean_sd(sig)},
                                 {"power_law", power_laws_from(sizes)},
                                 {"fit", form},
                                 {"collapse", points}});
    }
    out["burst_count_vs_n"] = {{"all", power_fit(ns, all_counts)}, {"pre", power_fit(ns, pre_counts)}};
    // A second view of D: the paper's form's cutoff Δ* of each N against N (groups whose
    // cutoff ended at its bound left out). It rests on the largest bursts as the collapse does,
    // but needs no overlap between the curves.
    out["cutoff_vs_n"] = power_fit(cutoff_ns, cutoffs);
    return out;
}

namespace {
std::string fmt(const json& v, const char* f = "%.3g") {
    if (!v.is_number()) return "—";
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v.get<double>());
    return buf;
}
std::string with_err(const json& v, const json& e, const char* f = "%.3f") {
    return e.is_number() ? fmt(v, f) + " ± " + fmt(e, f) : fmt(v, f);
}
}  // namespace

std::string scaling_markdown(const json& a) {
    std::string out = "Finite-size scaling of the pre-peak sizes: Δ^τ p_N(Δ) = F(Δ / N^D), Δ ≥ " + fmt(a["xmin"]) +
                      ", bootstrap " + fmt(a["bootstrap_used"], "%.0f") + " × " + a["bootstrap_unit"].get<std::string>() + "\n\n";
    out += "τ = " + with_err(a["tau"], a["tau_err"]) + ", D = " + with_err(a["D"], a["D_err"]) +
           ", collapse quality Q = " + fmt(a["quality"]) + "\n\n";
    out += "| N | runs | bursts | pre-peak bursts | τ (PL, Δ≥2) | τ (PL, Δ≥3) | τ (PL, Δ≥5) | paper's form τ, Δ*, c | "
           "post-peak bursts | post-peak breaks | onset ε (5th break) | ε_c | σ_c |\n";
    out += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& g : a["groups"]) {
        out += "| " + fmt(g["particles"], "%.0f") + " | " + std::to_string(g["runs"].size()) + " | " + fmt(g["bursts"]["mean"], "%.0f") +
               " | " + fmt(g["pre_bursts"]["mean"], "%.0f") + " | ";
        for (const auto& pl : g["power_law"]) out += with_err(pl["alpha"], pl["sigma"]) + " | ";
        const auto& f = g["fit"];
        out += f.is_null() ? std::string("—") : fmt(f["exponent"], "%.3f") + ", " + fmt(f["cutoff"]) + ", " + fmt(f["shape"]);
        out += " | " + fmt(g["post_burst_share"], "%.3f") + " | " + fmt(g["post_break_share"], "%.3f") + " | " +
               fmt(g["onset_strain"]["mean"], "%.3g") + " | " + fmt(g["peak_strain"]["mean"], "%.4g") + " | " +
               fmt(g["peak_stress"]["mean"], "%.4g") + " |\n";
    }
    const auto& all = a["burst_count_vs_n"]["all"];
    const auto& pre = a["burst_count_vs_n"]["pre"];
    out += "\nBurst count ∝ N^x: all x = " + with_err(all["exponent"], all["exponent_err"]) +
           ", pre-peak x = " + with_err(pre["exponent"], pre["exponent_err"]) + "\n";
    return out;
}

}  // namespace rockdem::analysis
