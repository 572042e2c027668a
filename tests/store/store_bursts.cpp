// The burst projection cache: "not cached" is not "no bursts", and replacing is atomic.
#include <catch2/catch.hpp>

#include "store_fixture.hpp"

using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {
BurstRow burst(int64_t idx, double first_t) {
    BurstRow b;
    b.idx = idx;
    b.first_t = first_t;
    b.last_t = first_t + 3;
    b.size = 4;
    b.energy = 0.25;
    b.duration = 3;
    if (idx > 0) b.wait_before = 30;
    b.x = 1;
    b.y = 2;
    b.z = 3;
    b.strain = 1e-3;
    b.phase = "pre";
    return b;
}
}  // namespace

TEST_CASE("bursts are cached per run and tc, and an empty set is a cached answer", "[store][bursts]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto run_id = begin_simulated_run(store);
    CHECK_FALSE(store.load_bursts(run_id, 25));
    CHECK_FALSE(store.count_bursts(run_id, 25));

    store.replace_bursts(run_id, 25, {});
    auto empty = store.load_bursts(run_id, 25);
    REQUIRE(empty);
    CHECK(empty->empty());
    CHECK(store.count_bursts(run_id, 25) == 0);

    std::vector<BurstRow> rows{burst(0, 10), burst(1, 40), burst(2, 80)};
    rows[2].wait_after = std::nullopt;
    rows[1].wait_after = 37;
    rows[2].phase = "post";
    store.replace_bursts(run_id, 25, rows);
    auto got = store.load_bursts(run_id, 25);
    REQUIRE(got);
    REQUIRE(got->size() == 3);
    CHECK_FALSE((*got)[0].wait_before);
    CHECK((*got)[1].wait_before == 30);
    CHECK((*got)[1].wait_after == 37);
    CHECK((*got)[2].phase == "post");
    CHECK((*got)[2].first_t == 80);
    CHECK(store.count_bursts(run_id, 25) == 3);
    CHECK_FALSE(store.load_bursts(run_id, 50));  // another tc is another projection

    store.replace_bursts(run_id, 25, std::vector<BurstRow>{burst(0, 5)});
    CHECK(store.load_bursts(run_id, 25)->size() == 1);

    auto bad = burst(1, 9);
    bad.phase = "during";
    std::vector<BurstRow> bad_rows{burst(0, 1), bad};
    CHECK_THROWS_WITH(store.replace_bursts(run_id, 25, bad_rows), Catch::Contains("CHECK"));
    CHECK(store.load_bursts(run_id, 25)->at(0).first_t == 5);  // the old set survived whole
    CHECK_THROWS_AS(store.replace_bursts(run_id + 5, 25, {}), StoreError);  // unknown run: foreign key
}
