// StoreWriter: what the stepping thread hands over arrives complete, in order, field by field;
// back-pressure never loses events; a writer failure reaches the stepping thread.
#include <catch2/catch.hpp>

#include <limits>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {
/// Streams events 1..n in steps of `per_call` through `sink`, with a curve point per call.
void stream(EventSink& sink, int64_t n, int64_t per_call) {
    std::vector<BreakEvent> batch;
    for (int64_t k = 1; k <= n;) {
        batch.clear();
        for (int64_t c = 0; c < per_call && k <= n; ++c, ++k) batch.push_back(synthetic_event(k));
        sink.on_breaks(batch);
        CurvePoint p;
        p.step = k;  // strictly increasing: one point per call
        p.strain = 1e-7 * static_cast<double>(k);
        p.stress = 1e-4 * static_cast<double>(k % 1000);
        p.broken = k - 1;
        sink.on_curve(p);
        sink.on_progress({Phase::loading, k, p.strain, static_cast<double>(k) / static_cast<double>(n)});
    }
}
}  // namespace

TEST_CASE("every field of a streamed event is stored, in order, seq 1..n", "[store][writer]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    StoreWriter writer(path, run_id);
    stream(writer, 1000, 7);
    writer.close();
    CHECK(writer.events_committed() == 1000);

    auto events = store.load_events(run_id);
    REQUIRE(events.size() == 1000);
    for (int64_t k = 1; k <= 1000; ++k) {
        const auto& got = events[static_cast<std::size_t>(k - 1)];
        auto want = synthetic_event(k);
        INFO("event " << k);
        REQUIRE(got.seq == k);
        CHECK(got.run_id == run_id);
        CHECK(got.t == static_cast<double>(want.step));
        CHECK(got.beam_id == want.beam_id);
        CHECK(got.i == want.i);
        CHECK(got.j == want.j);
        CHECK(got.x == want.midpoint.x);
        CHECK(got.y == want.midpoint.y);
        CHECK(got.z == want.midpoint.z);
        CHECK(got.energy == want.energy);
        CHECK(got.energy_axial == want.energy_axial);
        CHECK(got.energy_bend == want.energy_bend);
        CHECK(got.energy_torsion == want.energy_torsion);
        CHECK(got.axial_strain == want.axial_strain);
        CHECK(got.theta_i == want.theta_i);
        CHECK(got.theta_j == want.theta_j);
        CHECK(got.psi == want.psi);
        CHECK(got.stretch_term == want.stretch_term);
        CHECK(got.bend_term == want.bend_term);
        CHECK(got.mode == want.mode);
        CHECK(got.clamped == want.clamped);
        CHECK(got.strain == want.strain);
    }
    auto page = store.load_events(run_id, 990, 5);
    REQUIRE(page.size() == 5);
    CHECK(page.front().seq == 991);
    CHECK(page.back().seq == 995);
    CHECK(store.count_events(run_id) == 1000);

    auto curve = store.load_curve(run_id);
    CHECK(curve.size() == 143);  // ceil(1000 / 7) calls
    auto run = store.get_run(run_id);
    CHECK(run->breaks == 1000);
    CHECK(run->steps == 1001);  // the last progress step
}

TEST_CASE("a tiny queue applies back-pressure without losing events", "[store][writer]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    WriterOptions options;
    options.queue_capacity = 8;
    options.batch_events = 4;
    options.max_latency = std::chrono::milliseconds(1);
    StoreWriter writer(path, run_id, options);
    stream(writer, 3000, 3);
    writer.flush();
    CHECK(writer.events_committed() == 3000);
    CHECK(writer.batches_committed() > 3000 / 8);  // the queue really was small
    // A call larger than the whole queue is still accepted (it waits for an empty queue).
    std::vector<BreakEvent> big;
    for (int k = 3001; k <= 3100; ++k) big.push_back(synthetic_event(k));
    writer.on_breaks(big);
    writer.close();
    auto ro = Store::open_readonly(path);
    CHECK(ro.count_events(run_id) == 3100);
    CHECK(ro.load_events(run_id, 3099).at(0).seq == 3100);
}

TEST_CASE("flush makes everything handed over visible to other connections", "[store][writer]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    WriterOptions options;
    options.max_latency = std::chrono::hours(1);  // only flush() can make it commit
    options.batch_events = 1 << 20;
    StoreWriter writer(path, run_id, options);
    std::vector<BreakEvent> one{synthetic_event(1)};
    writer.on_breaks(one);
    writer.flush();
    CHECK(Store::open_readonly(path).count_events(run_id) == 1);
    writer.close();
}

TEST_CASE("progress is mirrored into the job row", "[store][writer]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto job = store.enqueue_job("{}", 25).job;
    REQUIRE(job.run_id);
    const int64_t run_id = *job.run_id;
    REQUIRE(store.claim_job());
    auto sample_id = store.save_sample("seed=1;sample={}", 1, R"({"particles":5})", tiny_sample(5));
    store.start_run(run_id, {sample_id, false, 1, 0.1});
    WriterOptions options;
    options.job_id = job.id;
    StoreWriter writer(path, run_id, options);
    writer.on_progress({Phase::loading, 420, 7.5e-5, 0.25});
    writer.close();
    auto got = store.get_job(job.id);
    CHECK(got->progress.phase == "loading");
    CHECK(got->progress.step == 420);
    CHECK(got->progress.strain == 7.5e-5);
    CHECK(got->progress.fraction == 0.25);
    CHECK(got->run_id == run_id);
}

TEST_CASE("a writer failure is thrown to the stepping thread, the stored prefix stays", "[store][writer][errors]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    WriterOptions options;
    options.max_latency = std::chrono::milliseconds(1);
    StoreWriter writer(path, run_id, options);
    std::vector<BreakEvent> good{synthetic_event(1), synthetic_event(2)};
    writer.on_breaks(good);
    writer.flush();
    auto bad = synthetic_event(3);
    bad.energy = std::numeric_limits<double>::quiet_NaN();  // SQLite stores NaN as NULL: NOT NULL fails
    std::vector<BreakEvent> poison{bad};
    writer.on_breaks(poison);
    CHECK_THROWS_WITH(writer.flush(), Catch::Contains("store writer") && Catch::Contains("NOT NULL"));
    std::vector<BreakEvent> more{synthetic_event(4)};
    CHECK_THROWS_AS(writer.on_breaks(more), StoreError);
    CHECK_THROWS_AS(writer.close(), StoreError);
    CHECK_NOTHROW(writer.close());  // reported once; closing again is a no-op
    CHECK(store.count_events(run_id) == 2);
}

TEST_CASE("a writer refuses a run that is unknown or not running", "[store][writer][errors]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    CHECK_THROWS_WITH(StoreWriter(path, run_id + 100), Catch::Contains("no run"));
    store.finish_run(run_id, RunFinish{});
    CHECK_THROWS_WITH(StoreWriter(path, run_id), Catch::Contains("not 'running'"));
}

TEST_CASE("events are not appended to a run that is no longer running", "[store][writer][errors]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    StoreWriter writer(path, run_id);
    std::vector<BreakEvent> first{synthetic_event(1)};
    writer.on_breaks(first);
    writer.flush();
    store.finish_run(run_id, RunFinish{});  // too early: the writer is still open
    std::vector<BreakEvent> late{synthetic_event(2)};
    writer.on_breaks(late);
    CHECK_THROWS_WITH(writer.close(), Catch::Contains("no longer 'running'"));
    CHECK(store.count_events(run_id) == 1);
    CHECK(store.get_run(run_id)->breaks == 1);
}

TEST_CASE("the column loader returns the events in seq order", "[store][writer]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    {
        StoreWriter writer(path, run_id);
        stream(writer, 50, 4);
        writer.close();
    }
    auto c = store.load_event_columns(run_id);
    REQUIRE(c.size() == 50);
    REQUIRE(c.strain.size() == 50);
    for (std::size_t k = 0; k < c.size(); ++k) {
        auto want = synthetic_event(static_cast<int64_t>(k) + 1);
        CHECK(c.seq[k] == static_cast<int64_t>(k) + 1);
        CHECK(c.t[k] == static_cast<double>(want.step));
        CHECK(c.x[k] == want.midpoint.x);
        CHECK(c.z[k] == want.midpoint.z);
        CHECK(c.energy[k] == want.energy);
        CHECK(c.strain[k] == want.strain);
    }
    NewRun imported;
    imported.kind = RunKind::imported;
    imported.tc = 1;
    std::vector<ImportedEvent> rows{{2, 0, 0, 0, 1}, {1, 0, 0, 0, 3}};
    auto id = store.create_imported_run(imported, rows);
    auto ic = store.load_event_columns(id);
    CHECK(ic.size() == 2);
    CHECK(ic.strain.empty());
    CHECK(ic.energy[0] == 3);
    CHECK(store.load_event_columns(999).size() == 0);
}
