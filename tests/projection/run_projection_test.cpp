// The projections of stored runs on a real SQLite file: bursts cached per (run, tc) and rebuilt
// for a tc the store does not hold, the peak from the stored curve, stats of stored runs.
#include <catch2/catch.hpp>

#include "projection/run_projection.hpp"
#include "store/store_fixture.hpp"
#include "store/store_writer.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using namespace rockdem::projection;
using store::test::TempDir;

namespace {
// Steps of the planted breaks: bursts {10,12,12}, {40}, {100,124}, {149}, {300,301} for tc = 25.
const int64_t kSteps[] = {10, 12, 12, 40, 100, 124, 149, 300, 301};

std::vector<store::ImportedEvent> catalogue() {
    std::vector<store::ImportedEvent> rows;
    for (int64_t s : kSteps) rows.push_back({static_cast<double>(s), 1.0 * s, 2.0, 3.0, 0.5});
    return rows;
}

int64_t import_run(store::Store& st) {
    store::NewRun run;
    run.kind = store::RunKind::imported;
    run.tc = 25;
    run.source = "test.csv";
    run.time_unit = "us";
    auto rows = catalogue();
    return st.create_imported_run(run, rows);
}
}  // namespace

TEST_CASE("bursts of a stored run are cached per (run, tc) and rebuilt for a new tc", "[projection]") {
    TempDir dir;
    auto st = store::Store::open(dir / "r.sqlite");
    const int64_t id = import_run(st);
    CHECK_FALSE(st.count_bursts(id, 25).has_value());

    auto a = run_bursts(st, id);
    REQUIRE(a.bursts.size() == 5);
    CHECK(a.tc == 25);
    CHECK(a.bursts[0].size == 3);
    CHECK(a.bursts[2].first_t == 100);
    CHECK(a.bursts[2].last_t == 124);
    CHECK_FALSE(a.peak.has_value());            // imported: no curve
    CHECK_FALSE(a.bursts[0].phase.has_value());
    CHECK(std::isnan(a.bursts[0].strain));
    CHECK(st.count_bursts(id, 25) == 5);

    // Served from the cache: equal field by field.
    auto b = run_bursts(st, id);
    REQUIRE(b.bursts.size() == a.bursts.size());
    for (std::size_t k = 0; k < a.bursts.size(); ++k) {
        CHECK(b.bursts[k].first_t == a.bursts[k].first_t);
        CHECK(b.bursts[k].size == a.bursts[k].size);
        CHECK(b.bursts[k].energy == a.bursts[k].energy);
        CHECK(b.bursts[k].wait_after == a.bursts[k].wait_after);
        CHECK(b.bursts[k].x == a.bursts[k].x);
    }
    // A tc the store does not hold: rebuilt (gap 25 now joins 124→149) and cached beside.
    auto c = run_bursts(st, id, 26.0);
    CHECK(c.bursts.size() == 4);
    CHECK(st.count_bursts(id, 26) == 4);
    CHECK(st.count_bursts(id, 25) == 5);
    // A cache that does not account for every event is not trusted.
    std::vector<store::BurstRow> stale = {to_row(a.bursts[0])};
    st.replace_bursts(id, 25, stale);
    CHECK(run_bursts(st, id).bursts.size() == 5);
    CHECK(st.count_bursts(id, 25) == 5);

    CHECK_THROWS_AS(run_bursts(st, id + 100), UnknownRun);
    CHECK_THROWS_AS(run_bursts(st, id, 0.0), std::invalid_argument);
}

TEST_CASE("a simulated run: peak from the stored curve splits pre/post and geometry comes from its sample", "[projection]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto st = store::Store::open(path);
    const int64_t id = store::test::begin_simulated_run(st);
    {
        store::StoreWriter w(path, id);
        // A triangle peaking at step 2000 (its ±500-step moving average peaks there too), with a
        // one-row spike at 1500 that the smoothing must ignore.
        for (int64_t s = 0; s <= 4000; s += 10) {
            CurvePoint p;
            p.step = s;
            p.strain = 1e-5 * s;
            p.stress = s == 1500 ? 5.0 : 1.0 - std::abs(s - 2000) / 4000.0;
            w.on_curve(p);
        }
        // Bursts start at 1910, 1940 (pre), 2000, 2049, 2200 (post).
        for (int64_t s : kSteps) {
            BreakEvent e;
            e.step = s + 1900;
            e.midpoint = {1.0, 2.0, 3.0};
            e.energy = 1.0;
            e.strain = 1e-5 * e.step;
            w.on_breaks(std::span<const BreakEvent>(&e, 1));
        }
        // A running run is never served from (or written to) the cache.
        w.flush();
        auto live = run_bursts(st, id);
        CHECK(live.bursts.size() == 5);
        CHECK_FALSE(st.count_bursts(id, 25).has_value());
        w.close();
    }
    st.finish_run(id, {});
    auto rb = run_bursts(st, id);
    REQUIRE(rb.peak.has_value());
    // The 1000-step window (docs/model.md §6.3) is not fooled by the spike: the peak stays at the
    // triangle's tip, within one row (the windows that also hold the spike win by a hair).
    CHECK(std::abs(rb.peak->step - 2000) <= 10);
    CHECK(rb.peak->strain == Approx(1e-5 * static_cast<double>(rb.peak->step)));
    CHECK(rb.peak->step % 10 == 0);
    REQUIRE(rb.bursts.size() == 5);
    const char* phases[] = {"pre", "pre", "post", "post", "post"};
    for (int k = 0; k < 5; ++k) CHECK(phase_name(*rb.bursts[k].phase) == std::string(phases[k]));
    REQUIRE(rb.geometry.has_value());
    CHECK(rb.geometry->diameter == 12.5);
    CHECK(rb.geometry->height == 28.75);
    CHECK(rb.bursts[0].strain == Approx(1e-5 * 1910));
    CHECK(st.count_bursts(id, 25) == 5);

    int64_t ids[] = {id};
    auto s = run_stats(st, ids, std::nullopt, {.bootstrap = 0});
    CHECK(s["tc"] == 25);
    CHECK(s["runs"][0]["run"] == id);
    CHECK(s["phases"]["all"]["bursts"] == 5);
    CHECK(s["phases"]["pre"]["bursts"] == 2);
    CHECK(s["peak_strain"].get<double>() == rb.peak->strain);  // the stats split at the run's one peak
}

TEST_CASE("bursts linked in space are never cached, and shapes come with cached bursts too", "[projection]") {
    TempDir dir;
    auto st = store::Store::open(dir / "r.sqlite");
    const int64_t id = import_run(st);  // x = step: the two breaks of {100, 124} are 24 apart
    auto temporal = run_bursts(st, id);  // cuts and caches the temporal bursts
    REQUIRE(temporal.bursts.size() == 5);
    CHECK_FALSE(temporal.bursts[0].rg.has_value());
    // Served from the cache, with shapes from the events: {100, 124} has rg 12 and, at link
    // 10, two clusters.
    auto shaped = run_bursts(st, id, std::nullopt, ClampedBreaks::include, {.shapes = true, .link = 10.0});
    REQUIRE(shaped.bursts.size() == 5);
    CHECK(*shaped.bursts[2].rg == Approx(12));
    CHECK(*shaped.bursts[2].clusters == 2);
    CHECK(*shaped.bursts[0].clusters == 1);  // {10, 12, 12}
    // rc = 10 splits {100, 124}; the cache of tc = 25 still holds the five temporal bursts.
    auto linked = run_bursts(st, id, std::nullopt, ClampedBreaks::include, {.rc = 10.0});
    CHECK(linked.bursts.size() == 6);
    CHECK(linked.options.rc == 10.0);
    CHECK(st.count_bursts(id, 25) == 5);
    CHECK(run_bursts(st, id).bursts.size() == 5);
    CHECK_THROWS_WITH(run_bursts(st, id, std::nullopt, ClampedBreaks::include, {.rc = -1.0}), Catch::Contains("rc"));
    int64_t ids[] = {id};
    StatsOptions opt;
    opt.bootstrap = 0;
    opt.rc = 10.0;
    auto s = run_stats(st, ids, std::nullopt, opt);
    CHECK(s["rc"] == 10);
    CHECK(s["phases"]["all"]["bursts"] == 6);
}
