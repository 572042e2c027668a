// The store's side of checkpoints (schema/README.md "Checkpoints and resume"): the writer
// records a checkpoint with the rows handed over before it and removes the superseded file; a
// resumed writer confirms the rows the store already holds beyond the checkpoint and appends
// only what follows, so no reader sees a row twice or a gap; a recomputed row that differs
// stops the writer with nothing written; resume_run accepts only an interrupted run with a
// checkpoint.
#include <catch2/catch.hpp>

#include <fstream>

#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

namespace {

void send(StoreWriter& w, int64_t from, int64_t to) {  // synthetic events from..to, one step at a time
    std::vector<BreakEvent> step;
    for (int64_t k = from; k <= to; ++k) {
        BreakEvent e = synthetic_event(k);
        if (!step.empty() && step.back().step != e.step) {
            w.on_breaks(step);
            step.clear();
        }
        step.push_back(e);
    }
    if (!step.empty()) w.on_breaks(step);
}

CurvePoint curve_at(int64_t step) {
    CurvePoint c;
    c.step = step;
    c.strain = 0x1p-22 * static_cast<double>(step);
    c.stress = 0x1p-12 * static_cast<double>(step);
    return c;
}

CheckpointInfo checkpoint(const std::filesystem::path& file, int64_t step, int64_t breaks) {
    std::ofstream(file) << "checkpoint of step " << step;
    CheckpointInfo c;
    c.step = step;
    c.breaks = breaks;
    c.path = file.string();
    c.bytes = 18;
    return c;
}

/// A run interrupted after events 1..50 and curve points up to step 16, with a checkpoint at
/// step 10 (events 1..32: synthetic event k breaks at step k / 3).
struct InterruptedRun {
    TempDir dir;
    std::filesystem::path path = dir / "s.sqlite";
    std::filesystem::path old_file = dir / "run-1-step-5.ckpt";
    std::filesystem::path file = dir / "run-1-step-10.ckpt";
    int64_t run = 0;
    InterruptedRun() {
        auto store = Store::open(path);
        run = begin_simulated_run(store);
        StoreWriter w(path, run);
        send(w, 1, 17);
        w.on_curve(curve_at(4));
        w.on_checkpoint(checkpoint(old_file, 5, 17));
        send(w, 18, 32);
        w.on_curve(curve_at(8));
        w.on_checkpoint(checkpoint(file, 10, 32));
        send(w, 33, 50);
        w.on_curve(curve_at(12));
        w.on_curve(curve_at(16));
        w.close();
        RunFinish f;
        f.status = RunStatus::interrupted;
        f.reason = "stopped";
        store.finish_run(run, f);
    }
};

}  // namespace

TEST_CASE("the writer records a checkpoint after its rows and removes the superseded file", "[store][checkpoint]") {
    InterruptedRun r;
    auto store = Store::open(r.path);
    auto run = *store.get_run(r.run);
    REQUIRE(run.checkpoint);
    CHECK(run.checkpoint->step == 10);
    CHECK(run.checkpoint->breaks == 32);
    CHECK(run.checkpoint->path == r.file.string());
    CHECK(run.checkpoint->bytes == 18);
    CHECK(!run.checkpoint->at.empty());
    CHECK(run.status == RunStatus::interrupted);
    CHECK(std::filesystem::exists(r.file));
    CHECK(!std::filesystem::exists(r.old_file));  // the store no longer points at it
    CHECK(store.count_events(r.run) == 50);
}

TEST_CASE("a resumed writer confirms the stored rows beyond the checkpoint and appends only what follows",
          "[store][checkpoint]") {
    InterruptedRun r;
    auto store = Store::open(r.path);
    store.resume_run(r.run);
    auto run = *store.get_run(r.run);
    CHECK(run.status == RunStatus::running);
    CHECK(run.resumes == 1);
    CHECK(!run.reason);
    CHECK(!run.finished_at);
    {
        WriterOptions o;
        o.resume = WriterOptions::Resume{10, 32};
        StoreWriter w(r.path, r.run, o);
        send(w, 33, 45);  // recomputed: already stored
        w.on_curve(curve_at(12));
        w.flush();
        CHECK(store.count_events(r.run) == 50);
        CHECK(store.get_run(r.run)->breaks == 50);  // the count a reader sees never goes back
        send(w, 46, 80);  // 46..50 stored, 51..80 new
        w.on_curve(curve_at(16));
        w.on_curve(curve_at(20));
        w.close();
    }
    const auto events = store.load_events(r.run);
    REQUIRE(events.size() == 80);
    for (std::size_t k = 0; k < events.size(); ++k) {
        CHECK(events[k].seq == static_cast<int64_t>(k + 1));
        CHECK(events[k].beam_id == synthetic_event(static_cast<int64_t>(k + 1)).beam_id);
    }
    const auto curve = store.load_curve(r.run);
    REQUIRE(curve.size() == 5);
    CHECK(curve.back().step == 20);
    CHECK(store.get_run(r.run)->breaks == 80);
}

TEST_CASE("a resumed writer whose recomputed event differs from the stored one stops and writes nothing",
          "[store][checkpoint]") {
    InterruptedRun r;
    auto store = Store::open(r.path);
    store.resume_run(r.run);
    WriterOptions o;
    o.resume = WriterOptions::Resume{10, 32};
    StoreWriter w(r.path, r.run, o);
    std::vector<BreakEvent> step = {synthetic_event(33)};
    step[0].beam_id += 1;  // another beam than the one stored as seq 33
    std::string error;
    try {
        w.on_breaks(step);
        send(w, 34, 60);  // may already see the writer's failure
        w.close();
    } catch (const StoreError& e) {
        error = e.what();
    }
    CHECK_THAT(error, Catch::Contains("does not reproduce the stored break event seq 33"));
    CHECK(store.count_events(r.run) == 50);
    CHECK(store.load_events(r.run, 32, 1)[0].beam_id == synthetic_event(33).beam_id);
}

TEST_CASE("resume_run accepts only an interrupted simulated run with a checkpoint", "[store][checkpoint]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    const int64_t running = begin_simulated_run(store);
    CHECK_THROWS_WITH(store.resume_run(running), Catch::Contains("only an interrupted simulated run"));
    RunFinish f;
    f.status = RunStatus::interrupted;
    store.finish_run(running, f);
    CHECK_THROWS_WITH(store.resume_run(running), Catch::Contains("has no checkpoint"));
    CHECK(store.get_run(running)->status == RunStatus::interrupted);
    CHECK_THROWS_WITH(store.resume_run(999), Catch::Contains("no run with id 999"));
}

TEST_CASE("a run that ends otherwise than interrupted no longer points at a checkpoint file", "[store][checkpoint]") {
    InterruptedRun r;
    auto store = Store::open(r.path);
    store.resume_run(r.run);
    RunFinish f;
    f.status = RunStatus::succeeded;
    f.state_hash = 0x0123456789abcdefull;
    store.finish_run(r.run, f);
    auto run = *store.get_run(r.run);
    REQUIRE(run.checkpoint);
    CHECK(run.checkpoint->step == 10);
    CHECK(!run.checkpoint->path);
    CHECK(run.state_hash == "0123456789abcdef");
}
