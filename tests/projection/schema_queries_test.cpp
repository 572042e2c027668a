// One peak and one numbering: a stored run whose curve has a wave spike away from its smooth
// peak, and whose bursts tie in size and energy. The stored peak, the statistics' split, the
// bursts cache and the example queries of schema/README.md must all give the same answers —
// the queries are taken from the README and run as users run them.
#include <catch2/catch.hpp>

#include <sqlite3.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "analysis/curve_peak.hpp"
#include "projection/run_projection.hpp"
#include "store/store_fixture.hpp"
#include "store/store_writer.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using namespace rockdem::projection;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

struct Row {
    int64_t idx = 0, size = 0;
    double energy = 0, first_t = 0, duration = 0;
    std::string phase;
};

std::vector<std::string> sql_blocks(const std::string& doc) {
    std::vector<std::string> out;
    static const std::regex block("```sql\n([\\s\\S]*?)```");
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it)
        out.push_back((*it)[1]);
    return out;
}

std::string block_with(const std::vector<std::string>& blocks, const std::string& needle) {
    for (const auto& b : blocks)
        if (b.find(needle) != std::string::npos) return b;
    FAIL("schema/README.md has no example query containing " << needle);
    return {};
}

/// Rows of a query with columns (idx, size, energy, first_t, duration, phase).
std::vector<Row> burst_rows(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    REQUIRE(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
    std::vector<Row> rows;
    while (sqlite3_step(s) == SQLITE_ROW) {
        Row r;
        r.idx = sqlite3_column_int64(s, 0);
        r.size = sqlite3_column_int64(s, 1);
        r.energy = sqlite3_column_double(s, 2);
        r.first_t = sqlite3_column_double(s, 3);
        r.duration = sqlite3_column_double(s, 4);
        if (sqlite3_column_type(s, 5) != SQLITE_NULL) r.phase = reinterpret_cast<const char*>(sqlite3_column_text(s, 5));
        rows.push_back(r);
    }
    sqlite3_finalize(s);
    sqlite3_close(db);
    return rows;
}

/// (step, is_peak) of the curve query.
std::vector<std::pair<int64_t, int64_t>> curve_rows(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    REQUIRE(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
    std::vector<std::pair<int64_t, int64_t>> rows;
    while (sqlite3_step(s) == SQLITE_ROW) rows.emplace_back(sqlite3_column_int64(s, 0), sqlite3_column_int64(s, 4));
    sqlite3_finalize(s);
    sqlite3_close(db);
    return rows;
}

}  // namespace

TEST_CASE("one peak everywhere, and schema/README.md's burst and curve queries return what the text says",
          "[projection][peak][docs]") {
    TempDir dir;
    const auto path = dir / "s.sqlite";
    std::vector<analysis::CurveRow> curve;
    {
        auto store = Store::open(path);
        const int64_t run_id = begin_simulated_run(store);
        REQUIRE(run_id == 1);  // the README's examples use run 1
        StoreWriter writer(path, run_id);
        // 30 bursts, 250 steps apart; burst b has 1 + b % 4 breaks 10 steps apart and every
        // break the dyadic energy 2^-10 (1 + b % 3): sizes and energies tie across bursts.
        for (int b = 0; b < 30; ++b)
            for (int k = 0; k <= b % 4; ++k) {
                BreakEvent e;
                e.step = 100 + 250 * b + 10 * k;
                e.beam_id = 100 * b + k;
                e.energy = 0x1p-10 * (1 + b % 3);
                e.strain = 1e-6 * static_cast<double>(e.step);
                writer.on_breaks(std::vector<BreakEvent>{e});
            }
        // A triangle peaking at step 4000 plus a one-point spike at step 2000: the spike is the
        // raw maximum, the 1000-step moving average is not fooled by it.
        for (int64_t s = 20; s <= 8000; s += 20) {
            CurvePoint p;
            p.step = s;
            p.strain = 1e-6 * static_cast<double>(s);
            p.stress = 1 - std::abs(static_cast<double>(s) - 4000) / 4000;
            if (s == 2000) p.stress = 3;
            writer.on_curve(p);
            curve.push_back({p.step, p.strain, p.stress});
        }
        writer.close();
        store.finish_run(run_id, RunFinish{});  // no explicit peak: the store finds it
        run_bursts(store, run_id, 25);           // fills the bursts cache for tc = 25
    }

    auto store = Store::open_readonly(path);
    const auto run = store.get_run(1);
    REQUIRE(run);
    REQUIRE(run->peak_step);
    // The stored peak is the one definition applied to the curve, at a curve point, not the spike.
    const auto expected = find_peak(curve);
    REQUIRE(expected);
    CHECK(*run->peak_step == expected->step);
    CHECK(*run->peak_strain == expected->strain);
    CHECK(*run->peak_stress == expected->stress);
    CHECK(*run->peak_step % 20 == 0);
    CHECK(std::abs(*run->peak_step - 4000) <= 520);
    // The statistics split at the stored peak.
    const std::vector<int64_t> ids = {1};
    StatsOptions options;
    options.bootstrap = 0;
    const auto stats = run_stats(store, ids, 25, options);
    CHECK(stats["peak_strain"].get<double>() == *run->peak_strain);
    CHECK(stats["runs"][0]["peak"]["step"].get<int64_t>() == *run->peak_step);

    const std::string doc = file_bytes(std::filesystem::path(ROCKDEM_SOURCE_DIR) / "schema" / "README.md");
    const auto blocks = sql_blocks(doc);
    const auto cached = burst_rows(path, block_with(blocks, "FROM bursts WHERE run_id = 1 AND tc = 25"));
    const auto direct = burst_rows(path, block_with(blocks, "WITH e AS"));
    REQUIRE(cached.size() == 10);
    REQUIRE(direct.size() == cached.size());
    int pre = 0, post = 0;
    for (std::size_t k = 0; k < cached.size(); ++k) {
        INFO("row " << k);
        CHECK(direct[k].idx == cached[k].idx);
        CHECK(direct[k].size == cached[k].size);
        CHECK(direct[k].energy == Approx(cached[k].energy));
        CHECK(direct[k].first_t == cached[k].first_t);
        CHECK(direct[k].duration == cached[k].duration);
        CHECK(direct[k].phase == cached[k].phase);
        // idx numbers bursts from 0 in time order: burst b starts at 100 + 250 b.
        CHECK(cached[k].first_t == 100 + 250 * cached[k].idx);
        CHECK(cached[k].phase == (cached[k].first_t < static_cast<double>(*run->peak_step) ? "pre" : "post"));
        (cached[k].phase == "pre" ? pre : post)++;
    }
    CHECK(pre > 0);
    CHECK(post > 0);

    const auto rows = curve_rows(path, block_with(blocks, "is_peak"));
    REQUIRE(rows.size() == curve.size());
    int marked = 0;
    for (const auto& [step, is_peak] : rows)
        if (is_peak == 1) {
            ++marked;
            CHECK(step == *run->peak_step);
        }
    CHECK(marked == 1);
}
