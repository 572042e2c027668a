// Runs: provenance at the start, summary at the end, imported catalogues.
#include <catch2/catch.hpp>

#include <limits>

#include "rockdem/version.hpp"
#include "store/store_writer.hpp"
#include "store_fixture.hpp"

using namespace rockdem;
using namespace rockdem::store;
using namespace rockdem::store::test;

TEST_CASE("a run records its provenance and, at the end, its summary", "[store][runs]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    auto run = store.get_run(run_id);
    REQUIRE(run);
    CHECK(run->status == RunStatus::running);
    CHECK(run->kind == RunKind::simulated);
    CHECK(run->provenance.version == version());
    CHECK(run->provenance.git_commit == git_commit());
    // The build's flags are recorded with the run, and they say whether it is a native build.
    CHECK(run->provenance.build_flags == build_flags());
    CHECK(run->provenance.build_flags.find("-O") != std::string::npos);
    CHECK((run->provenance.build_flags.find("-march=native") != std::string::npos) == bool(ROCKDEM_TEST_NATIVE));
    CHECK(run->provenance.pid == getpid());
    CHECK(run->provenance.threads == 1);
    CHECK_FALSE(run->provenance.host.empty());
    CHECK(run->tc == 25);
    CHECK(run->dt == 0.1);
    CHECK(run->created_at.size() == 24);  // 2026-01-02T03:04:05.678Z

    {
        StoreWriter writer(path, run_id);
        // A curve rising to 3.0 at step 60, then falling; breaks begin at step 20.
        const double stress[] = {0.0, 1.0, 2.5, 3.0, 2.0, 0.5};
        for (int k = 0; k < 6; ++k) {
            CurvePoint p;
            p.step = 20 * k;
            p.strain = 1e-4 * k;
            p.stress = stress[k];
            writer.on_curve(p);
        }
        auto e = synthetic_event(60);  // step 20
        e.strain = 1e-4;
        std::vector<BreakEvent> one{e};
        writer.on_breaks(one);
        writer.close();
    }
    RunFinish finish;
    finish.load_seconds = 1.5;
    finish.wall_seconds = 2.0;
    store.finish_run(run_id, finish);
    run = store.get_run(run_id);
    CHECK(run->status == RunStatus::succeeded);
    // 100 steps are shorter than the 1000-step peak window (docs/model.md §6.3): no peak, not
    // the raw maximum (tests/analysis/schema_queries_test.cpp has a run long enough for one).
    CHECK_FALSE(run->peak_stress);
    CHECK_FALSE(run->peak_step);
    CHECK_FALSE(run->peak_strain);
    CHECK(run->final_strain == Approx(5e-4));
    CHECK(run->steps == 100);
    CHECK(run->breaks == 1);
    CHECK(run->first_break_strain == 1e-4);
    CHECK(run->wall_seconds == 2.0);
    CHECK_FALSE(run->reason);
    CHECK(run->finished_at);
    CHECK_THROWS_WITH(store.finish_run(run_id, finish), Catch::Contains("not 'running'"));
    CHECK_THROWS_WITH(store.finish_run(run_id + 9, finish), Catch::Contains("no run"));
    CHECK(store.count_runs() == 1);
    CHECK(store.list_runs().size() == 1);
}

TEST_CASE("a failed run keeps its reason and its events", "[store][runs]") {
    TempDir dir;
    auto store = Store::open(dir / "s.sqlite");
    auto run_id = begin_simulated_run(store);
    RunFinish f;
    f.status = RunStatus::failed;
    f.reason = "non-finite force on particle 17 at step 900";
    store.finish_run(run_id, f);
    auto run = store.get_run(run_id);
    CHECK(run->status == RunStatus::failed);
    CHECK(run->reason == f.reason);
    CHECK_FALSE(run->peak_stress);  // no curve, no peak
}

TEST_CASE("an imported catalogue becomes a run of events in time order", "[store][runs][import]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    NewRun run;
    run.kind = RunKind::imported;
    run.tc = 0.5;
    run.time_unit = "s";
    run.source = "lab.csv";
    std::vector<ImportedEvent> rows{{3.0, 1, 2, 3, 10}, {1.0, 4, 5, 6, 20}, {2.0, 7, 8, 9, 30}, {1.0, 0, 0, 0, 40}};
    auto id = store.create_imported_run(run, rows);
    auto r = store.get_run(id);
    CHECK(r->kind == RunKind::imported);
    CHECK(r->status == RunStatus::succeeded);
    CHECK_FALSE(r->sample_id);
    CHECK(r->time_unit == "s");
    CHECK(r->source == "lab.csv");
    CHECK(r->breaks == 4);
    auto events = store.load_events(id);
    REQUIRE(events.size() == 4);
    // Sorted by t, ties in catalogue order.
    CHECK(events[0].t == 1.0);
    CHECK(events[0].energy == 20);
    CHECK(events[1].energy == 40);
    CHECK(events[2].t == 2.0);
    CHECK(events[3].t == 3.0);
    CHECK(events[3].seq == 4);
    CHECK_FALSE(events[0].beam_id);
    CHECK_FALSE(events[0].strain);
}

TEST_CASE("a catalogue with a non-finite value is refused and stores nothing", "[store][runs][import][errors]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    NewRun run;
    run.kind = RunKind::imported;
    run.tc = 1;
    std::vector<ImportedEvent> rows{{1, 0, 0, 0, 1}, {2, 0, std::numeric_limits<double>::infinity(), 0, 1}};
    CHECK_THROWS_WITH(store.create_imported_run(run, rows), Catch::Contains("row 2") && Catch::Contains("y"));
    CHECK(store.count_runs() == 0);

    auto id = store.begin_run(run);
    std::vector<ImportedEvent> first{{1, 0, 0, 0, 1}};
    store.import_events(id, first);
    CHECK_THROWS_WITH(store.import_events(id, rows), Catch::Contains("row 2"));
    std::vector<ImportedEvent> more{{5, 0, 0, 0, 1}, {4, 0, 0, 0, 2}};
    store.import_events(id, more);
    auto events = store.load_events(id);
    REQUIRE(events.size() == 3);
    CHECK(events[1].seq == 2);
    CHECK(events[1].t == 4);
    store.finish_run(id, RunFinish{});
    CHECK(store.get_run(id)->breaks == 3);
    CHECK_THROWS_WITH(store.import_events(id, more), Catch::Contains("not 'running'"));

    auto sim = begin_simulated_run(store);
    CHECK_THROWS_WITH(store.import_events(sim, more), Catch::Contains("not 'imported'"));
    NewRun no_tc = run;
    no_tc.tc = 0;
    CHECK_THROWS_WITH(store.begin_run(no_tc), Catch::Contains("tc"));
}

TEST_CASE("a run records how it kept time", "[store][runs]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    CHECK_FALSE(store.get_run(run_id)->time_scale);  // not yet known
    TimeScale t;
    t.mode = TimeMode::physical;
    t.dt = 0.27;
    t.strain_per_step = 3.1e-9;
    t.tc_steps = 1450;
    t.ramp_steps = 3300;  // no column: read back as 0
    t.wave.c_l = 0.55;    // neither
    t.wave_speed = 0.55;
    t.wave_speed_affine = 0.71;
    t.crossing_steps = 1449.6;
    t.q_h = 2.2e-5;
    store.record_time_scale(run_id, t);
    RunFinish finish;
    finish.steps = 900000;
    store.finish_run(run_id, finish);
    const auto run = store.get_run(run_id);
    REQUIRE(run->time_scale);
    CHECK(run->time_scale->mode == TimeMode::physical);
    CHECK(run->time_scale->tc_steps == 1450);
    CHECK(run->tc == 1450);  // the run's bursts are cut at its own t_c
    CHECK(run->dt == 0.27);
    CHECK(run->time_scale->strain_per_step == 3.1e-9);
    CHECK(run->time_scale->wave_speed == 0.55);
    CHECK(run->time_scale->wave_speed_affine == 0.71);
    CHECK(run->time_scale->crossing_steps == 1449.6);
    CHECK(run->time_scale->q_h == 2.2e-5);
    CHECK(run->steps == 900000);
    CHECK(run->time_scale->driving() == Driving::constant);
    CHECK(run->time_scale->hold_steps == 0);
    CHECK(run->time_scale->ramp_steps == 0);
    CHECK(run->time_scale->wave.c_l == 0);
    CHECK_FALSE(run->held_steps);
    // The columns hold the words of the name tables.
    CHECK(RawDb(path, true).text("SELECT time_mode || ' ' || driving FROM runs WHERE id = " + std::to_string(run_id)) ==
          "physical constant");
    // A bad t_c is refused, and a finished run takes no time scale.
    auto other = begin_simulated_run(store);
    t.tc_steps = 0;
    CHECK_THROWS_WITH(store.record_time_scale(other, t), Catch::Contains("tc"));
    t.tc_steps = 1450;
    t.mode = TimeMode::literal;
    CHECK_THROWS_AS(store.record_time_scale(run_id, t), StoreError);
}

TEST_CASE("an adiabatically driven run records its hold and, at the end, the steps it held", "[store][runs]") {
    TempDir dir;
    auto path = dir / "s.sqlite";
    auto store = Store::open(path);
    auto run_id = begin_simulated_run(store);
    TimeScale t;
    t.mode = TimeMode::physical;
    t.dt = 0.4;
    t.strain_per_step = 2e-8;
    t.tc_steps = 217.8;
    t.hold_steps = 218;
    store.record_time_scale(run_id, t);
    RunFinish finish;
    finish.steps = 680930;
    finish.held_steps = 182218;
    store.finish_run(run_id, finish);
    const auto run = store.get_run(run_id);
    REQUIRE(run->time_scale);
    CHECK(run->time_scale->driving() == Driving::adiabatic);
    CHECK(run->time_scale->hold_steps == 218);
    CHECK(run->held_steps == 182218);
    CHECK(RawDb(path, true).text("SELECT driving FROM runs WHERE id = " + std::to_string(run_id)) == "adiabatic");
    // A negative hold is refused.
    auto other = begin_simulated_run(store);
    t.hold_steps = -1;
    CHECK_THROWS_WITH(store.record_time_scale(other, t), Catch::Contains("hold_steps"));
}
