#include "analysis/stats_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

namespace rockdem::analysis {

namespace {

using nlohmann::json;

constexpr const char* kNone = "—";

std::optional<double> number(const json& j) {
    if (j.is_number()) return j.get<double>();
    return std::nullopt;
}
// j[a][b]… without throwing on a missing or null step.
const json& at(const json& j, std::initializer_list<const char*> path) {
    static const json null_json;
    const json* p = &j;
    for (const char* k : path) {
        if (!p->is_object() || !p->contains(k)) return null_json;
        p = &(*p)[k];
    }
    return *p;
}

// Four significant digits for values, two for errors: enough to compare with the paper's
// two-to-three-digit figures, and what the test reads back.
std::string fmt(std::optional<double> v, const char* spec = "%.4g") {
    if (!v || !std::isfinite(*v)) return kNone;
    char buf[32];
    std::snprintf(buf, sizeof buf, spec, *v);
    return buf;
}
std::string fmt_err(std::optional<double> v) { return fmt(v, "%.2g"); }
std::string ratio(std::optional<double> a, std::optional<double> b, double scale = 1) {
    if (!a || !b || *b == 0) return kNone;
    return fmt(*a / *b * scale);
}

std::string percent(std::optional<double> part, std::optional<double> whole) {
    std::string r = ratio(part, whole, 100);
    return r == kNone ? r : r + " %";
}

struct Row {
    std::string observable, ours, err = kNone, xmin = kNone, n = kNone, paper;
};

bool at_bound(const json& fit, const char* parameter) {
    for (const auto& h : at(fit, {"at_bound"}))
        if (h.value("parameter", "") == parameter) return true;
    return false;
}

// Exponent, shape and cutoff of one quantity's paper's-form fit. `per` divides the cutoff (tc for
// durations and waiting times, which the paper gives in units of tc).
struct QuantityRows {
    const char* quantity;
    const char* exponent, *shape, *cutoff;
    const char* paper_exponent, *paper_shape, *paper_cutoff;
    bool in_tc;
};

// " (95 % profile lo–hi)" beside the bootstrap error; an open end prints as "…".
std::string profile_interval(const json& fit) {
    const json& ci = at(fit, {"exponent_profile_ci95"});
    if (!ci.is_array() || ci.size() != 2 || (!ci[0].is_number() && !ci[1].is_number())) return "";
    auto end = [](const json& v) { return v.is_number() ? fmt(v.get<double>()) : std::string("…"); };
    return " (95 % profile " + end(ci[0]) + "–" + end(ci[1]) + ")";
}

// A fit the answer marks unreliable (docs/model.md §8.5) stays out of the table; its numbers
// and reasons go to the notes under it.
bool unreliable(const json& fit) { return at(fit, {"reliable"}).is_boolean() && !fit["reliable"].get<bool>(); }

std::string reasons_of(const json& fit) {
    std::string r;
    for (const auto& x : at(fit, {"unreliable"}))
        if (x.is_string()) r += (r.empty() ? "" : "; ") + x.get<std::string>();
    return r;
}

void distribution_rows(std::vector<Row>& rows, std::vector<std::string>& notes, const json& phase, const char* phase_name,
                       const QuantityRows& q, std::optional<double> tc) {
    const json& fit = at(phase, {q.quantity, "fit"});
    if (unreliable(fit)) {
        const std::string n = fmt(number(at(fit, {"n"})), "%.0f");
        for (auto [label, paper] : {std::pair{q.exponent, q.paper_exponent}, std::pair{q.shape, q.paper_shape},
                                   std::pair{q.cutoff, q.paper_cutoff}})
            rows.push_back({label, "— (unreliable fit)", kNone, fmt(number(at(fit, {"xmin"}))), n, paper});
        notes.push_back(std::string(phase_name) + " " + q.quantity + ": " + q.exponent + " = " +
                        fmt(number(at(fit, {"exponent"}))) + " ± " + fmt_err(number(at(fit, {"exponent_err"}))) +
                        ", cutoff " + fmt(number(at(fit, {"cutoff"}))) + ", shape " + fmt(number(at(fit, {"shape"}))) +
                        " — not shown: " + reasons_of(fit));
        return;
    }
    const std::string xmin = fmt(number(at(fit, {"xmin"})));
    const std::string n = fmt(number(at(fit, {"n"})), "%.0f");
    auto mark = [&](std::string s, const char* parameter) {
        return at_bound(fit, parameter) && s != kNone ? s + " (at bound)" : s;
    };
    rows.push_back({q.exponent, fmt(number(at(fit, {"exponent"}))),
                    fmt_err(number(at(fit, {"exponent_err"}))) + profile_interval(fit), xmin, n, q.paper_exponent});
    rows.push_back({q.shape, mark(fmt(number(at(fit, {"shape"}))), "shape"), fmt_err(number(at(fit, {"shape_err"}))), xmin,
                    n, q.paper_shape});
    const auto cutoff = number(at(fit, {"cutoff"})), cutoff_err = number(at(fit, {"cutoff_err"}));
    std::string c = q.in_tc ? ratio(cutoff, tc) : fmt(cutoff);
    std::string ce = q.in_tc ? (cutoff_err && tc ? fmt_err(*cutoff_err / *tc) : kNone) : fmt_err(cutoff_err);
    // A shape at its bound makes the cutoff a hard edge (c = 5) or a pure exponential limit
    // (c = 0.1), not the paper's stretched form: the cutoff row says so too.
    if (!at_bound(fit, "cutoff") && at_bound(fit, "shape") && c != kNone) c += " (shape at bound)";
    rows.push_back({q.cutoff, mark(c, "cutoff"), ce, xmin, n, q.paper_cutoff});
}

void scaling_row(std::vector<Row>& rows, const json& phase, const char* relation, const char* label, const char* paper) {
    const json& r = at(phase, {relation});
    std::string range = kNone;
    if (at(r, {"range"}).is_array() && r["range"].size() == 2 && r["range"][0].is_number())
        range = "Δ " + fmt(number(r["range"][0])) + "–" + fmt(number(r["range"][1]));
    // n: the bursts in the fitted bins.
    rows.push_back({label, fmt(number(at(r, {"exponent"}))), fmt_err(number(at(r, {"exponent_err"}))), range,
                    fmt(number(at(r, {"n_fitted"})), "%.0f"), paper});
}

// The onset strains of the answer's runs (docs/model.md §8.1): one run's value, or the mean
// over an ensemble's runs with their range.
void onset_rows(std::vector<Row>& rows, const json& runs) {
    struct Item {
        const char* label, *key, *paper;
    };
    const Item items[] = {{"first break ε", "first_break_strain", "≈ 0.0015"},
                          {"ε at the 5th break", "fifth_break_strain", kNone},
                          {"ε at 0.5 % of the pre-peak breaks", "fraction_break_strain", kNone}};
    for (const auto& item : items) {
        std::vector<double> v;
        double breaks = 0, rank = 0;
        if (runs.is_array())
            for (const auto& r : runs)
                if (auto x = number(at(r, {"onset", item.key}))) {
                    v.push_back(*x);
                    breaks += number(at(r, {"onset", "pre_peak_breaks"})).value_or(0);
                    rank = number(at(r, {"onset", "fraction_break"})).value_or(0);
                }
        Row row{item.label, kNone, kNone, kNone, kNone, item.paper};
        if (v.size() == 1) {
            row.ours = fmt(v[0]);
            if (std::string(item.key) == "fraction_break_strain") row.xmin = "break " + fmt(rank, "%.0f");
            row.n = fmt(breaks, "%.0f");
        } else if (v.size() > 1) {
            double sum = 0, lo = v[0], hi = v[0];
            for (double x : v) sum += x, lo = std::min(lo, x), hi = std::max(hi, x);
            row.ours = fmt(sum / static_cast<double>(v.size())) + " (mean of " + std::to_string(v.size()) + " runs)";
            row.xmin = fmt(lo) + "–" + fmt(hi);
            row.n = fmt(breaks, "%.0f");
        }
        rows.push_back(row);
    }
}

// D2 of the last four C(r) windows: one run's slope, or the mean over an ensemble's runs.
std::string d2_of(const json& phase) {
    const json& ci = at(phase, {"correlation_integral"});
    if (ci.is_object()) return fmt(number(at(ci, {"last_windows", "slope"})));
    if (!ci.is_array() || ci.empty()) return kNone;
    double sum = 0;
    int k = 0;
    for (const auto& r : ci)
        if (auto s = number(at(r, {"last_windows", "slope"}))) sum += *s, ++k;
    return k ? fmt(sum / k) + " (mean of " + std::to_string(k) + " runs)" : kNone;
}

}  // namespace

std::string stats_markdown(const json& s) {
    const json& phases = at(s, {"phases"});
    const bool has_pre = at(phases, {"pre"}).is_object();
    // The table's phase: pre-peak as the paper reports, else the one phase the answer holds
    // (`--phase post`), else all.
    const bool only_post = !has_pre && !at(phases, {"all"}).is_object() && at(phases, {"post"}).is_object();
    const char* main_phase = has_pre ? "pre" : only_post ? "post" : "all";
    const json& P = at(phases, {main_phase});
    const json& all = at(phases, {"all"});
    const json& post = at(phases, {"post"});
    const auto tc = number(at(s, {"tc"}));
    const std::size_t runs = at(s, {"runs"}).is_array() ? s["runs"].size() : 0;

    std::vector<Row> rows;
    std::vector<std::string> notes;
    std::optional<double> bursts_all = number(at(all, {"bursts"}));
    rows.push_back({"bursts per sample (all phases)", runs && bursts_all ? fmt(*bursts_all / runs) : kNone, kNone, kNone,
                    fmt(bursts_all, "%.0f"), "2000–2200"});
    rows.push_back({"post-peak share of bursts", percent(number(at(post, {"bursts"})), bursts_all), kNone, kNone,
                    kNone, "≈ 3 %"});
    rows.push_back({"post-peak share of broken beams",
                    percent(number(at(post, {"breaks"})), number(at(all, {"breaks"}))), kNone, kNone, kNone,
                    "≈ 12 %"});
    onset_rows(rows, at(s, {"runs"}));
    distribution_rows(rows, notes, P, main_phase, {"size", "size exponent τ", "size shape c", "size cutoff Δ*", "2.22", "1.5", "1200", false}, tc);
    distribution_rows(rows, notes, P, main_phase, {"energy", "energy exponent α", "energy shape c_E", "energy cutoff E* (code units)", "2.02",
                                "1.0", "1.1e7 (not comparable)", false}, tc);
    distribution_rows(rows, notes, P, main_phase, {"duration", "duration exponent β", "duration shape c_T", "duration cutoff T*/t_c", "2.4",
                                "1.5", "170", true}, tc);
    distribution_rows(rows, notes, P, main_phase, {"waiting", "waiting-time exponent z", "waiting-time shape c_w", "waiting cutoff t_w*/t_c",
                                "2.0", "1.2", "1600", true}, tc);
    scaling_row(rows, P, "energy_vs_size", "ν_E, ⟨E⟩ ∝ Δ^ν_E", "1.15");
    if (post.is_object() && !only_post) scaling_row(rows, post, "energy_vs_size", "ν_E post-peak", "1.0");
    scaling_row(rows, P, "duration_vs_size", "ν_T, ⟨T⟩ ∝ Δ^ν_T", "0.8");
    scaling_row(rows, P, "wait_after_vs_size", "ν_w, ⟨t_w^a⟩ ∝ Δ^ν_w", "1.37 (large Δ)");
    for (auto [key, label, paper] : {std::tuple{"alpha", "α predicted (τ + ν_E − 1)/ν_E", "2.06"},
                                    std::tuple{"beta", "β predicted (τ + ν_T − 1)/ν_T", "2.53"}}) {
        const json& c = at(P, {"scaling_checks", key});
        // The prediction rests on τ: an unreliable size fit keeps it out too.
        if (unreliable(at(P, {"size", "fit"}))) {
            rows.push_back({label, "— (τ unreliable)", kNone, kNone, kNone, paper});
            continue;
        }
        std::string z = number(at(c, {"z"})) ? " (z = " + fmt(number(c["z"]), "%.2g") + ")" : "";
        rows.push_back({label, fmt(number(at(c, {"predicted"}))) + z, fmt_err(number(at(c, {"predicted_err"}))), kNone,
                        kNone, paper});
    }
    rows.push_back({"D2 of the last 4 C(r) windows (all phases)", d2_of(all), kNone, kNone, kNone, "2.55"});

    std::ostringstream out;
    std::string ids;
    for (std::size_t k = 0; k < runs; ++k) ids += (k ? ", " : "") + at(s["runs"][k], {"run"}).dump();
    out << "Run" << (runs == 1 ? " " : "s ") << ids << ": tc = " << fmt(tc) << ", phase " << main_phase
        << " unless stated, clamp-adjacent breaks " << (at(s, {"clamped"}) == "exclude" ? "excluded" : "included")
        << ", ± = bootstrap standard deviation (" << at(s, {"bootstrap"}).dump() << " replicates, by "
        << (at(s, {"bootstrap_unit"}).is_string() ? s["bootstrap_unit"].get<std::string>() : std::string(kNone))
        << ") for the distribution fits, beside the exponent's 95 % profile-likelihood interval; for the ν rows the "
           "standard error of the unweighted log-bin fit over the stated Δ range; n of the onset rows: pre-peak breaks.\n\n";
    out << "| observable | ours | ± | xmin / range | n | paper |\n";
    out << "| --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : rows)
        out << "| " << r.observable << " | " << r.ours << " | " << r.err << " | " << r.xmin << " | " << r.n << " | "
            << r.paper << " |\n";
    // Durations are T = t_Δ − t_1 (0 for a single break): say how many bursts the fit leaves out.
    if (const auto excluded = number(at(P, {"duration", "excluded"}))) {
        out << "\nDurations T = t_last − t_first, fitted over T > 0: " << fmt(excluded, "%.0f") << " of the "
            << fmt(number(at(P, {"bursts"})), "%.0f") << " bursts (phase " << main_phase << ") have T = 0 and are left out ("
            << fmt(number(at(P, {"duration", "single_break"})), "%.0f") << " single breaks); ⟨T⟩(Δ) starts at Δ = 2.\n";
    }
    if (!notes.empty()) {
        out << "\nUnreliable fits (too few values, too little range, a degenerate cutoff or a shape at its lower bound; "
               "docs/model.md §8.5):\n\n";
        for (const auto& n : notes) out << "- " << n << "\n";
    }
    return out.str();
}

}  // namespace rockdem::analysis
