// break_events is append-only, enforced by the database itself: a user with `sqlite3` cannot
// update or delete an event, and neither can our own code.
#include <catch2/catch.hpp>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("UPDATE and DELETE on break_events are refused by the database", "[store][append-only]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    int64_t run_id = 0;
    {
        auto store = Store::open(path);
        run_id = begin_simulated_run(store);
        StoreWriter writer(path, run_id);
        std::vector<rockdem::BreakEvent> events;
        for (int k = 1; k <= 10; ++k) events.push_back(synthetic_event(k));
        writer.on_breaks(events);
        writer.close();
    }
    RawDb raw(path);
    auto rid = std::to_string(run_id);
    auto fingerprint = [&] { return raw.text("SELECT group_concat(seq || ':' || t || ':' || energy, ',') FROM break_events"); };
    auto before = fingerprint();
    REQUIRE(raw.one("SELECT count(*) FROM break_events") == 10);

    CHECK_THAT(raw.exec("UPDATE break_events SET energy = 0 WHERE run_id = " + rid),
               Catch::Contains("append-only") && Catch::Contains("UPDATE"));
    CHECK_THAT(raw.exec("DELETE FROM break_events WHERE seq = 3"), Catch::Contains("append-only") && Catch::Contains("DELETE"));
    CHECK_THAT(raw.exec("DELETE FROM break_events"), Catch::Contains("append-only"));
    // An UPSERT's update branch is an UPDATE: refused.
    CHECK_THAT(raw.exec("INSERT INTO break_events (run_id, seq, t, x, y, z, energy) VALUES (" + rid +
                        ", 1, 0, 0, 0, 0, 0) ON CONFLICT (run_id, seq) DO UPDATE SET energy = 0"),
               Catch::Contains("append-only"));
    // A second event with a stored seq is refused by the primary key.
    CHECK_THAT(raw.exec("INSERT INTO break_events (run_id, seq, t, x, y, z, energy) VALUES (" + rid + ", 5, 0, 0, 0, 0, 0)"),
               Catch::Contains("UNIQUE"));
    CHECK(fingerprint() == before);
    // Deleting the run the events belong to is refused by the foreign key.
    CHECK_FALSE(raw.exec("PRAGMA foreign_keys=ON; DELETE FROM runs WHERE id = " + rid).empty());
    CHECK(raw.one("SELECT count(*) FROM runs") == 1);
}
