// The Markdown table of the exponents read back against the answer it was made from.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "analysis/stats.hpp"
#include "analysis/stats_table.hpp"
#include "synthetic.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using nlohmann::json;

namespace {
// Table cells: "| a | b | … |" split on " | ".
std::vector<std::string> cells_of(const std::string& line) {
    std::vector<std::string> out;
    std::string s = line.substr(2, line.size() - 4);
    std::size_t from = 0;
    for (std::size_t k; (k = s.find(" | ", from)) != std::string::npos; from = k + 3) out.push_back(s.substr(from, k - from));
    out.push_back(s.substr(from));
    return out;
}
std::map<std::string, std::vector<std::string>> rows_of(const std::string& md) {
    std::map<std::string, std::vector<std::string>> rows;
    std::istringstream in(md);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("| ", 0) == 0) {
            auto c = cells_of(line);
            rows[c[0]] = c;
        }
    return rows;
}
double cell_number(const std::string& c) { return std::strtod(c.c_str(), nullptr); }

// A planted run with a peak: sizes of the paper's form, breaks 1 step apart, gaps tc + Pareto.
RunBursts planted(std::size_t n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    test::DiscreteSampler sizes(1.8, 1, 100, 1.5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<EventPoint> ev;
    double t = 0;
    for (std::size_t b = 0; b < n; ++b) {
        const auto size = static_cast<int>(sizes(rng));
        for (int k = 0; k < size; ++k) ev.push_back({t + k, u(rng) * 400, u(rng) * 400, u(rng) * 1000, u(rng) + 0.1, 1e-7 * t});
        t += size - 1 + 25 + std::floor(25 * std::pow(1 - u(rng), -1.0));
    }
    RunBursts r;
    r.run_id = 9;
    r.tc = 25;
    r.peak = Peak{static_cast<int64_t>(0.9 * t), 0.9e-7 * t, 1.0};
    r.bursts = find_bursts(ev, 25, r.peak);
    r.geometry = SampleGeometry{438.57, 1008.71};
    return r;
}
}  // namespace

TEST_CASE("the Markdown table holds the answer's own numbers beside the paper's", "[analysis][table]") {
    auto run = planted(6000, 21);
    StatsOptions opt;
    opt.bootstrap = 20;
    const json s = compute_stats(std::span<const RunBursts>(&run, 1), 25, opt);
    const std::string md = stats_markdown(s);
    INFO(md);
    auto rows = rows_of(md);
    const json& pre = s["phases"]["pre"];
    REQUIRE(rows.count("size exponent τ"));
    const auto& tau = rows["size exponent τ"];
    CHECK(cell_number(tau[1]) == Approx(pre["size"]["fit"]["exponent"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(tau[2]) == Approx(pre["size"]["fit"]["exponent_err"].get<double>()).epsilon(0.05));
    CHECK(cell_number(tau[3]) == Approx(pre["size"]["fit"]["xmin"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(tau[4]) == pre["size"]["fit"]["n"].get<double>());
    CHECK(tau[5] == "2.22");
    // A reliable fit's exponent is in its row; an unreliable one's is not (docs/model.md §8.5).
    auto exponent_row = [&](const char* row, const char* quantity) {
        const json& fit = pre[quantity]["fit"];
        INFO(quantity << ": " << fit.dump());
        if (fit["reliable"].get<bool>())
            CHECK(cell_number(rows[row][1]) == Approx(fit["exponent"].get<double>()).epsilon(5e-4));
        else
            CHECK(rows[row][1] == "— (unreliable fit)");
    };
    exponent_row("energy exponent α", "energy");
    exponent_row("duration exponent β", "duration");
    exponent_row("waiting-time exponent z", "waiting");
    // Cutoffs of times in units of tc, as the seed states them.
    if (pre["waiting"]["fit"]["reliable"].get<bool>())
        CHECK(cell_number(rows["waiting cutoff t_w*/t_c"][1]) ==
              Approx(pre["waiting"]["fit"]["cutoff"].get<double>() / 25).epsilon(5e-4));
    CHECK(cell_number(rows["ν_E, ⟨E⟩ ∝ Δ^ν_E"][1]) == Approx(pre["energy_vs_size"]["exponent"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(rows["ν_E post-peak"][1]) ==
          Approx(s["phases"]["post"]["energy_vs_size"]["exponent"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(rows["ν_T, ⟨T⟩ ∝ Δ^ν_T"][1]) == Approx(pre["duration_vs_size"]["exponent"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(rows["ν_w, ⟨t_w^a⟩ ∝ Δ^ν_w"][1]) ==
          Approx(pre["wait_after_vs_size"]["exponent"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(rows["α predicted (τ + ν_E − 1)/ν_E"][1]) ==
          Approx(pre["scaling_checks"]["alpha"]["predicted"].get<double>()).epsilon(5e-4));
    CHECK(cell_number(rows["post-peak share of bursts"][1]) ==
          Approx(100.0 * s["phases"]["post"]["bursts"].get<double>() / 6000).epsilon(5e-4));
    CHECK(cell_number(rows["bursts per sample (all phases)"][1]) == 6000);
    CHECK(cell_number(rows["D2 of the last 4 C(r) windows (all phases)"][1]) ==
          Approx(s["phases"]["all"]["correlation_integral"]["last_windows"]["slope"].get<double>()).epsilon(5e-4));
    CHECK(md.find("phase pre") != std::string::npos);
}

TEST_CASE("the table marks a cutoff at its bound and shows missing phases as a dash", "[analysis][table]") {
    // Sizes whose tail bends upwards (integer power laws 2.5 and 1.8 mixed 4:1), no peak (so no
    // pre/post): the paper's form's cutoff is unresolved, at its bound or a hard edge c = 5.
    std::mt19937_64 rng(4);
    test::DiscreteSampler steep(2.5, 1, 0, 1), flat(1.8, 1, 0, 1);
    std::vector<EventPoint> ev;
    double t = 0;
    for (int b = 0; b < 3000; ++b) {
        const auto size = static_cast<int>(b % 5 == 0 ? flat(rng) : steep(rng));
        for (int k = 0; k < size; ++k) ev.push_back({t + k, 0, 0, 0, 1.0});
        t += size + 100;
    }
    RunBursts r;
    r.run_id = 1;
    r.tc = 25;
    r.bursts = find_bursts(ev, 25);
    StatsOptions opt;
    opt.bootstrap = 0;
    const json s = compute_stats(std::span<const RunBursts>(&r, 1), 25, opt);
    REQUIRE_FALSE(s["phases"]["all"]["size"]["fit"]["at_bound"].empty());
    auto rows = rows_of(stats_markdown(s));
    CHECK(rows["size cutoff Δ*"][1].find("at bound)") != std::string::npos);
    CHECK(rows["size exponent τ"][1].find("at bound") == std::string::npos);
    CHECK(rows["post-peak share of bursts"][1] == "—");
    CHECK(rows["ν_E post-peak"].empty());
}
