// The onset of breaking of a stored run whose first break is an outlier: reported per run in
// the stats answer (from the events and, the second time, from the bursts cache) and in the
// Markdown table.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/stats_table.hpp"
#include "projection/run_projection.hpp"
#include "store/store_fixture.hpp"
#include "store/store_writer.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using namespace rockdem::projection;
using nlohmann::json;
using store::test::TempDir;

namespace {

constexpr double kStrainPerStep = 1e-6;

// One outlier break at step 10 (strain 1e-5), then the bulk: bursts of 20 breaks on consecutive
// steps, 50 steps apart (a gap of 31 ≥ tc), from step 1000 to 7000. The curve rises linearly to
// its peak at step 5000 and falls after it.
int64_t bulk_step(int64_t i) { return 1000 + 50 * (i / 20) + i % 20; }
constexpr int64_t kBulk = 2400;

int64_t outlier_run(store::Store& st, const std::filesystem::path& path) {
    const int64_t id = store::test::begin_simulated_run(st);
    {
        store::StoreWriter w(path, id);
        auto brk = [&](int64_t step) {
            BreakEvent e;
            e.step = step;
            e.midpoint = {1.0, 2.0, 3.0};
            e.energy = 1.0;
            e.strain = kStrainPerStep * static_cast<double>(step);
            w.on_breaks(std::span<const BreakEvent>(&e, 1));
        };
        brk(10);
        for (int64_t i = 0; i < kBulk; ++i) brk(bulk_step(i));
        for (int64_t s = 0; s <= 8000; s += 10) {
            const double strain = kStrainPerStep * static_cast<double>(s);
            w.on_curve({s, strain, s <= 5000 ? static_cast<double>(s) : 10000.0 - static_cast<double>(s)});
        }
        w.close();
    }
    st.finish_run(id, {});
    return id;
}

std::map<std::string, std::vector<std::string>> table_rows(const std::string& md) {
    std::map<std::string, std::vector<std::string>> rows;
    std::istringstream in(md);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("| ", 0) != 0) continue;
        std::vector<std::string> c;
        const std::string s = line.substr(2, line.size() - 4);
        std::size_t from = 0;
        for (std::size_t k; (k = s.find(" | ", from)) != std::string::npos; from = k + 3) c.push_back(s.substr(from, k - from));
        c.push_back(s.substr(from));
        rows[c[0]] = c;
    }
    return rows;
}

}  // namespace

TEST_CASE("onset of a stored run: reported per run in the stats answer and in the Markdown table",
          "[projection][onset]") {
    TempDir dir;
    auto path = dir / "o.sqlite";
    auto st = store::Store::open(path);
    const int64_t id = outlier_run(st, path);
    const int64_t ids[] = {id};
    StatsOptions opt;
    opt.bootstrap = 0;
    opt.phases = {"all"};
    // Twice: the second answer comes from the bursts cache, which reads only the first breaks.
    for (int pass = 0; pass < 2; ++pass) {
        INFO("pass " << pass);
        const json s = run_stats(st, ids, std::nullopt, opt);
        const json& onset = s["runs"][0]["onset"];
        INFO(onset.dump());
        REQUIRE(onset.is_object());
        const int64_t peak = s["runs"][0]["peak"]["step"].get<int64_t>();
        REQUIRE(peak > 4000);
        REQUIRE(peak < 6000);
        // Pre-peak breaks: the outlier and the breaks of the bulk bursts starting before the peak.
        int64_t pre = 1;
        for (int64_t i = 0; i < kBulk; ++i) pre += bulk_step(i - i % 20) < peak;
        CHECK(onset["pre_peak_breaks"].get<int64_t>() == pre);
        CHECK(onset["first_break_strain"].get<double>() == Approx(10 * kStrainPerStep));
        CHECK(onset["fifth_break_strain"].get<double>() == Approx(bulk_step(3) * kStrainPerStep));
        const auto rank = static_cast<int64_t>(std::ceil(0.005 * static_cast<double>(pre)));
        REQUIRE(rank > 5);  // the two robust onsets are different breaks
        const double rank_strain = static_cast<double>(bulk_step(rank - 2)) * kStrainPerStep;
        CHECK(onset["fraction"] == 0.005);
        CHECK(onset["fraction_break"] == rank);
        CHECK(onset["fraction_break_strain"].get<double>() == Approx(rank_strain));

        auto rows = table_rows(stats_markdown(s));
        REQUIRE(rows.count("first break ε"));
        CHECK(std::strtod(rows["first break ε"][1].c_str(), nullptr) == Approx(1e-5).epsilon(1e-3));
        CHECK(rows["first break ε"][5] == "≈ 0.0015");
        CHECK(std::strtod(rows["ε at the 5th break"][1].c_str(), nullptr) ==
              Approx(bulk_step(3) * kStrainPerStep).epsilon(1e-3));
        CHECK(std::strtod(rows["ε at 0.5 % of the pre-peak breaks"][1].c_str(), nullptr) == Approx(rank_strain).epsilon(1e-3));
        CHECK(rows["ε at 0.5 % of the pre-peak breaks"][3] == "break " + std::to_string(rank));
    }
}
