// Statistics with and without the clamp-adjacent breaks (docs/model.md §6.3a) of a stored run:
// the flagged breaks are dropped before the bursts are cut, and the cache keeps every event's.
#include <catch2/catch.hpp>

#include <filesystem>
#include <span>
#include <stdexcept>

#include "projection/run_projection.hpp"
#include "store/store_fixture.hpp"
#include "store/store_writer.hpp"

using namespace rockdem;
using namespace rockdem::analysis;
using namespace rockdem::projection;
using store::test::TempDir;

namespace {
// tc = 25. With every break: bursts {100, 120c, 140}, {300c}, {500, 510}, {700c, 710c}
// (c = flagged clamped) = 4 bursts of 8 breaks. Without the flagged ones: 120 is gone, so 100
// and 140 are 40 apart and split; {300} and {700, 710} vanish: {100}, {140}, {500, 510} =
// 3 bursts of 4 breaks, 4 breaks excluded.
struct Planted {
    int64_t step;
    bool clamped;
};
const Planted kEvents[] = {{100, false}, {120, true}, {140, false}, {300, true},
                           {500, false}, {510, false}, {700, true}, {710, true}};

int64_t planted_store_run(store::Store& st, const std::filesystem::path& path) {
    const int64_t id = store::test::begin_simulated_run(st);
    {
        store::StoreWriter w(path, id);
        for (const auto& p : kEvents) {
            BreakEvent e;
            e.step = p.step;
            e.clamped = p.clamped;
            e.midpoint = {1.0 * p.step, 2.0, 3.0};
            e.energy = 1.0;
            e.strain = 1e-5 * p.step;
            w.on_breaks(std::span<const BreakEvent>(&e, 1));
        }
        w.close();
    }
    st.finish_run(id, {});
    return id;
}
}  // namespace

TEST_CASE("clamped=exclude drops the flagged breaks before the bursts are cut", "[projection][clamped]") {
    TempDir dir;
    auto path = dir / "c.sqlite";
    auto st = store::Store::open(path);
    const int64_t id = planted_store_run(st, path);

    auto with = run_bursts(st, id);
    REQUIRE(with.bursts.size() == 4);
    CHECK(with.bursts[0].size == 3);
    CHECK(with.clamped_excluded == 0);
    auto without = run_bursts(st, id, std::nullopt, ClampedBreaks::exclude);
    REQUIRE(without.bursts.size() == 3);
    CHECK(without.bursts[0].size == 1);
    CHECK(without.bursts[1].first_t == 140);
    CHECK(without.bursts[2].size == 2);
    CHECK(without.clamped_excluded == 4);
    CHECK(without.clamped_unknown == 0);
    // The cache keeps the bursts of every event.
    CHECK(st.count_bursts(id, 25) == 4);
    CHECK(run_bursts(st, id).bursts.size() == 4);

    const int64_t ids[] = {id};
    StatsOptions opt;
    opt.bootstrap = 0;
    auto a = run_stats(st, ids, std::nullopt, opt);
    CHECK(a["clamped"] == "include");
    CHECK(a["phases"]["all"]["bursts"] == 4);
    CHECK(a["phases"]["all"]["breaks"] == 8);
    CHECK(a["runs"][0]["clamped_excluded"] == 0);
    opt.clamped = ClampedBreaks::exclude;
    auto b = run_stats(st, ids, std::nullopt, opt);
    CHECK(b["clamped"] == "exclude");
    CHECK(b["phases"]["all"]["bursts"] == 3);
    CHECK(b["phases"]["all"]["breaks"] == 4);
    CHECK(b["runs"][0]["bursts"] == 3);
    CHECK(b["runs"][0]["clamped_excluded"] == 4);

    CHECK(parse_clamped("exclude") == ClampedBreaks::exclude);
    CHECK_THROWS_AS(parse_clamped("no"), std::invalid_argument);
}

