// Store::collect_run: a run of another store copied under a new id with its sample, events and
// curve, verified by counts and the content hash; a second collect copies nothing; a sample
// key that names other particles, or a run still running, is refused with nothing written.
#include <catch2/catch.hpp>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

/// A member store: one sample, one succeeded run with `events` synthetic events and 40 curve points.
int64_t finished_member(const std::filesystem::path& path, int64_t events, const std::string& key = "seed=1;sample={}") {
    auto s = Store::open(path);
    const int64_t run = begin_simulated_run(s, key);
    {
        StoreWriter w(path, run);
        // In step order, as the engine emits them: each step's breaks, then its curve point.
        int64_t k = 1;
        for (int64_t c = 0; c < 40; ++c) {
            const int64_t step = 1 + c * (events / 3 / 40 + 1);
            std::vector<BreakEvent> batch;
            for (; k <= events && synthetic_event(k).step <= step; ++k) batch.push_back(synthetic_event(k));
            // One step's breaks per call.
            for (std::size_t a = 0; a < batch.size();) {
                std::size_t b = a;
                while (b < batch.size() && batch[b].step == batch[a].step) ++b;
                w.on_breaks(std::span<const BreakEvent>(batch.data() + a, b - a));
                a = b;
            }
            CurvePoint p;
            p.step = step;
            p.strain = 1e-5 * static_cast<double>(c);
            p.stress = 0.001 * static_cast<double>(c);
            p.broken = k - 1;
            w.on_curve(p);
        }
        w.close();
    }
    s.finish_run(run, RunFinish{});
    return run;
}

int64_t count(const std::filesystem::path& db, const std::string& sql) {
    RawDb raw(db, true);
    return raw.one(sql);
}

}  // namespace

TEST_CASE("collect copies a finished run with its sample, events and curve, and a second collect copies nothing",
          "[store][collect]") {
    TempDir dir;
    const auto member = dir / "member.sqlite";
    const int64_t source_run = finished_member(member, 1000);
    const std::string source_hash = Store::open_readonly(member).run_content_hash(source_run);

    const auto main_db = dir / "main.sqlite";
    auto main = Store::open(main_db);
    main.save_sample("other sample", 7, R"({"particles":3})", tiny_sample(3));  // ids differ from the member's
    NewEnsemble e;
    e.config_json = "{}";
    e.tc = 25;
    e.executor = Executor::slurm;
    e.work_dir = dir.path().string();
    e.members = {{1, R"({"seed":1})", member.string()}};
    const int64_t ens = main.create_slurm_ensemble(e);

    auto first = main.collect_run(member, source_run, std::make_pair(ens, int64_t{0}));
    CHECK_FALSE(first.already);
    CHECK_FALSE(first.sample_reused);
    CHECK(first.events == 1000);
    CHECK(first.curve_points == 40);
    CHECK(first.content_hash == source_hash);
    CHECK(main.run_content_hash(first.run_id) == source_hash);
    CHECK(main.count_events(first.run_id) == 1000);
    REQUIRE(first.sample_id);
    CHECK(*first.sample_id != 1);  // a new id in this store
    CHECK(main.load_sample(*first.sample_id).position.size() == 5);
    CHECK(main.get_run(first.run_id)->status == RunStatus::succeeded);
    auto stored = main.load_events(first.run_id);
    REQUIRE(stored.size() == 1000);
    CHECK(stored[499].energy == synthetic_event(500).energy);
    CHECK(stored[499].beam_id == synthetic_event(500).beam_id);
    CHECK(main.get_ensemble(ens)->members[0].run_id == first.run_id);

    auto second = main.collect_run(member, source_run, std::make_pair(ens, int64_t{0}));
    CHECK(second.already);
    CHECK(second.run_id == first.run_id);
    CHECK(second.events == first.events);
    CHECK(second.content_hash == first.content_hash);
    CHECK(count(main_db, "SELECT count(*) FROM runs") == 1);
    CHECK(count(main_db, "SELECT count(*) FROM break_events") == 1000);
    CHECK(count(main_db, "SELECT count(*) FROM samples") == 2);
    CHECK(count(main_db, "SELECT count(*) FROM collected_runs") == 1);

    // A second member on the same sample (same key, same particles and beams) reuses it.
    const auto member2 = dir / "member2.sqlite";
    const int64_t run2 = finished_member(member2, 300);
    auto third = main.collect_run(member2, run2);
    CHECK(third.sample_reused);
    CHECK(third.sample_id == first.sample_id);
    CHECK(third.run_id != first.run_id);
    CHECK(main.run_content_hash(third.run_id) == third.content_hash);
    CHECK(count(main_db, "SELECT count(*) FROM samples") == 2);
}

TEST_CASE("collect refuses a run that is still running and a sample key with other particles, writing nothing",
          "[store][collect]") {
    TempDir dir;
    const auto running = dir / "running.sqlite";
    int64_t running_run = 0;
    {
        auto s = Store::open(running);
        running_run = begin_simulated_run(s);
    }
    const auto main_db = dir / "main.sqlite";
    auto main = Store::open(main_db);
    CHECK_THROWS_WITH(main.collect_run(running, running_run), Catch::Contains("only succeeded runs are collected"));

    const auto member = dir / "member.sqlite";
    const int64_t run = finished_member(member, 50);
    main.save_sample("seed=1;sample={}", 1, R"({"particles":4})", tiny_sample(4));  // same key, other content
    CHECK_THROWS_WITH(main.collect_run(member, run), Catch::Contains("other particles or beams"));
    CHECK(count(main_db, "SELECT count(*) FROM runs") == 0);
    CHECK(count(main_db, "SELECT count(*) FROM break_events") == 0);
    CHECK(count(main_db, "SELECT count(*) FROM collected_runs") == 0);
}

namespace {

/// Changes one stored event behind the store's back, as a hand edit with the sqlite3 shell
/// would (the append-only trigger is lifted for the edit and put back).
void edit_event(const std::filesystem::path& db, int64_t run, int64_t seq, const std::string& set) {
    RawDb raw(db);
    const std::string trigger = raw.text("SELECT sql FROM sqlite_master WHERE name = 'break_events_no_update'");
    REQUIRE_FALSE(trigger.empty());
    REQUIRE(raw.exec("DROP TRIGGER break_events_no_update") == "");
    REQUIRE(raw.exec("UPDATE break_events SET " + set + " WHERE run_id = " + std::to_string(run) +
                     " AND seq = " + std::to_string(seq)) == "");
    REQUIRE(raw.exec(trigger) == "");
}

}  // namespace

TEST_CASE("collect again refuses a member run changed since it was collected, and a changed copy, saying which",
          "[store][collect]") {
    TempDir dir;
    const auto member = dir / "member.sqlite";
    const int64_t source_run = finished_member(member, 300);
    const auto main_db = dir / "main.sqlite";
    auto main = Store::open(main_db);
    const auto first = main.collect_run(member, source_run);
    REQUIRE_FALSE(first.already);
    auto unchanged = [&] {
        CHECK(count(main_db, "SELECT count(*) FROM runs") == 1);
        CHECK(count(main_db, "SELECT count(*) FROM break_events") == 300);
        CHECK(count(main_db, "SELECT count(*) FROM collected_runs") == 1);
        CHECK(RawDb(main_db, true).text("SELECT content_hash FROM collected_runs") == first.content_hash);
    };

    SECTION("an event of the source edited after the collect") {
        edit_event(member, source_run, 17, "energy = energy * 2");
        const std::string now = Store::open_readonly(member).run_content_hash(source_run);
        REQUIRE(now != first.content_hash);
        CHECK_THROWS_WITH(main.collect_run(member, source_run),
                          Catch::Contains("run " + std::to_string(source_run) + " of " +
                                          std::filesystem::weakly_canonical(member).string() +
                                          " changed since it was collected as run " + std::to_string(first.run_id)) &&
                              Catch::Contains("its content hash is now " + now) &&
                              Catch::Contains("recorded at the collect " + first.content_hash) &&
                              Catch::Contains("nothing was changed"));
        unchanged();
        // Put back, the source is the collected run again: recognised, nothing copied.
        edit_event(member, source_run, 17, "energy = energy / 2");
        auto again = main.collect_run(member, source_run);
        CHECK(again.already);
        CHECK(again.run_id == first.run_id);
        unchanged();
    }
    SECTION("the run's summary in the source edited after the collect") {
        REQUIRE(RawDb(member).exec("UPDATE runs SET peak_stress = 1.5 WHERE id = " + std::to_string(source_run)) == "");
        CHECK_THROWS_WITH(main.collect_run(member, source_run), Catch::Contains("changed since it was collected"));
        unchanged();
    }
    SECTION("the copy's event edited in the main store") {
        edit_event(main_db, first.run_id, 250, "strain = 0.5");
        CHECK_THROWS_WITH(main.collect_run(member, source_run),
                          Catch::Contains("the copy of run " + std::to_string(source_run)) &&
                              Catch::Contains("(run " + std::to_string(first.run_id) +
                                              " of this store) no longer matches its source") &&
                              Catch::Contains("; the source: 300, 40, " + first.content_hash) &&
                              Catch::Contains("nothing was changed"));
        unchanged();
    }
    SECTION("a curve point of the copy removed in the main store") {
        REQUIRE(RawDb(main_db).exec("DELETE FROM curve_points WHERE run_id = " + std::to_string(first.run_id) +
                                    " AND step = (SELECT max(step) FROM curve_points)") == "");
        CHECK_THROWS_WITH(main.collect_run(member, source_run),
                          Catch::Contains("no longer matches its source (300 events, 39 curve points"));
        CHECK(count(main_db, "SELECT count(*) FROM collected_runs") == 1);
    }
}
