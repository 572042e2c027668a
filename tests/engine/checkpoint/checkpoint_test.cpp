// Checkpoints of a loading run (rockdem/checkpoint.hpp, docs/model.md §6.6) through the engine's
// interface: a run stopped at a step boundary and resumed from its checkpoint continues to the
// same break events (step, beam, strain), curve and final state hash as the uninterrupted run,
// also when resumed twice; writing checkpoints changes nothing; a truncated, corrupted or
// mismatched checkpoint (format, binary, sample, configuration, threads) is refused by name.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <tuple>
#include <unistd.h>
#include <vector>

#include "checkpoint/checkpoint_file.hpp"
#include "engine/loading/lattice_samples.hpp"
#include "rockdem/checkpoint.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;
using rockdem::testing::LatticeSpec;
using rockdem::testing::lattice_sample;

namespace {

/// Records events and curve; sets `stop` once it sees step `stop_at` (the run then stops at
/// the next step boundary).
struct Recorder final : EventSink {
    std::vector<std::tuple<int64_t, int32_t, double>> breaks;
    std::vector<std::tuple<int64_t, double, double>> curve;
    std::vector<CheckpointInfo> checkpoints;
    std::atomic<bool>* stop = nullptr;
    int64_t stop_at = -1;
    void on_breaks(std::span<const BreakEvent> events) override {
        for (const auto& e : events) breaks.emplace_back(e.step, e.beam_id, e.strain);
        if (stop && stop_at >= 0 && events[0].step >= stop_at) stop->store(true);
    }
    void on_curve(const CurvePoint& p) override {
        curve.emplace_back(p.step, p.strain, p.stress);
        if (stop && stop_at >= 0 && p.step >= stop_at) stop->store(true);
    }
    void on_progress(const Progress&) override {}
    void on_checkpoint(const CheckpointInfo& c) override { checkpoints.push_back(c); }
};

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        char templ[] = "/tmp/rockdem-ckpt-XXXXXX";
        path = mkdtemp(templ);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

Sample disordered(uint64_t seed = 5) {
    LatticeSpec spec;
    spec.nx = 5, spec.ny = 5, spec.nz = 12;  // 300 polydisperse particles, jittered
    spec.spacing = 3.5, spec.r_min = 1, spec.r_max = 2, spec.jitter = 0.3, spec.seed = seed;
    return lattice_sample(spec);
}

RunConfig config(int threads = 2) {
    RunConfig c;
    c.threads = threads;
    c.loading.clamp_thickness = 2.5;
    c.loading.strain_rate_per_step = 2e-6;
    c.loading.ramp_steps = -1;
    c.loading.curve_interval = 10;
    c.loading.wave_speed = WaveSpeedSource::affine;  // the time scale does not matter here
    return c;
}

CheckpointIdentity identity(const Sample& s, uint64_t config_hash = 42) {
    return {sample_fingerprint(s), config_hash, product_fingerprint()};
}

CheckpointPolicy policy(const std::filesystem::path& dir, const CheckpointIdentity& id, std::atomic<bool>* stop,
                        int64_t every_steps = 0) {
    CheckpointPolicy p;
    p.every_steps = every_steps;
    p.stop = stop;
    p.identity = id;
    p.path_for = [dir](int64_t step) { return dir / ("step-" + std::to_string(step) + ".ckpt"); };
    return p;
}

struct Reference {
    Recorder sink;
    LoadingResult result;
};

const Reference& uninterrupted() {
    static const Reference ref = [] {
        Reference r;
        const Sample s = disordered();
        const RunConfig c = config();
        r.result = run_loading(s, c, resolve_time_scale(s, c), r.sink, nullptr, nullptr);
        return r;
    }();
    return ref;
}

/// Keeps what a first attempt emitted up to the checkpoint step (the store's view after a kill:
/// everything beyond is recomputed and confirmed by the resumed writer).
void keep_until(Recorder& r, int64_t step) {
    std::erase_if(r.breaks, [&](const auto& b) { return std::get<0>(b) > step; });
    std::erase_if(r.curve, [&](const auto& c) { return std::get<0>(c) > step; });
}

std::string read_all(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void write_all(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << bytes;
}

std::string refusal(const Sample& s, const RunConfig& c, const std::filesystem::path& file, const CheckpointIdentity& id) {
    try {
        load_checkpoint(s, c, file, id);
    } catch (const CheckpointError& e) {
        return e.what();
    }
    return "(loaded)";
}

}  // namespace

TEST_CASE("a run stopped at a step and resumed from its checkpoint equals the uninterrupted run", "[checkpoint]") {
    const Reference& ref = uninterrupted();
    REQUIRE(ref.sink.breaks.size() > 30);
    const int64_t end = ref.result.steps;
    const Sample s = disordered();
    const RunConfig c = config();
    // Early (the ramp, no break yet), in the middle of the breaking, near the end; the last
    // run is stopped twice (a resumed run resumed again).
    const std::vector<std::vector<int64_t>> stops = {{137}, {end / 2 + 3}, {end - 50}, {end / 3, (2 * end) / 3 + 7}};
    for (const auto& at : stops) {
        TempDir dir;
        std::atomic<bool> stop{false};
        const CheckpointIdentity id = identity(s);
        Recorder all;
        std::optional<ResumePoint> from;
        for (std::size_t k = 0; k <= at.size(); ++k) {
            Recorder part;
            part.stop = &stop;
            part.stop_at = k < at.size() ? at[k] : -1;
            stop = false;
            const CheckpointPolicy p = policy(dir.path, id, &stop);
            try {
                LoadingResult r = from ? run_loading(std::move(*from), part, nullptr, &p)
                                       : run_loading(s, c, resolve_time_scale(s, c), part, nullptr, &p);
                REQUIRE(k == at.size());
                INFO("stopped at " << at.front());
                all.breaks.insert(all.breaks.end(), part.breaks.begin(), part.breaks.end());
                all.curve.insert(all.curve.end(), part.curve.begin(), part.curve.end());
                CHECK(r.state_hash == ref.result.state_hash);
                CHECK(r.steps == ref.result.steps);
                CHECK(r.breaks == ref.result.breaks);
                CHECK(r.peak_step == ref.result.peak_step);
                CHECK(r.peak_stress == ref.result.peak_stress);
                CHECK(r.first_break_step == ref.result.first_break_step);
                CHECK(r.stop_reason == ref.result.stop_reason);
            } catch (const Interrupted& e) {
                REQUIRE(k < at.size());
                CHECK(e.checkpoint.step >= at[k]);
                CHECK(e.checkpoint.step <= at[k] + 10);  // the stop is seen at a curve point, every 10 steps
                REQUIRE(part.checkpoints.size() == 1);
                CHECK(part.checkpoints[0].path == e.checkpoint.path);
                keep_until(part, e.checkpoint.step);
                all.breaks.insert(all.breaks.end(), part.breaks.begin(), part.breaks.end());
                all.curve.insert(all.curve.end(), part.curve.begin(), part.curve.end());
                CHECK(static_cast<int64_t>(all.breaks.size()) == e.checkpoint.breaks);
                from.emplace(load_checkpoint(s, c, e.checkpoint.path, id));
                CHECK(from->header().step == e.checkpoint.step);
            }
        }
        CHECK(all.breaks == ref.sink.breaks);
        CHECK(all.curve == ref.sink.curve);
    }
}

TEST_CASE("writing checkpoints every few steps leaves the trajectory unchanged", "[checkpoint]") {
    const Reference& ref = uninterrupted();
    const Sample s = disordered();
    const RunConfig c = config();
    TempDir dir;
    Recorder sink;
    const CheckpointPolicy p = policy(dir.path, identity(s), nullptr, 250);
    const LoadingResult r = run_loading(s, c, resolve_time_scale(s, c), sink, nullptr, &p);
    CHECK(sink.checkpoints.size() == static_cast<std::size_t>((r.steps - 1) / 250));
    CHECK(r.state_hash == ref.result.state_hash);
    CHECK(sink.breaks == ref.sink.breaks);
    CHECK(sink.curve == ref.sink.curve);
    // Each file says what it is: its step and the beams broken by then.
    const CheckpointInfo& mid = sink.checkpoints[sink.checkpoints.size() / 2];
    const CheckpointHeader h = read_checkpoint_header(mid.path);
    CHECK(h.step == mid.step);
    CHECK(h.breaks == mid.breaks);
    CHECK(h.lanes == 2);
    CHECK(h.format == kCheckpointFormat);
    CHECK(std::filesystem::file_size(mid.path) == mid.bytes);
    int64_t broken_by_then = 0;
    for (const auto& b : ref.sink.breaks) broken_by_then += std::get<0>(b) <= mid.step ? 1 : 0;
    CHECK(h.breaks == broken_by_then);
}

TEST_CASE("bad checkpoints are refused with the reason and nothing is loaded", "[checkpoint]") {
    const Sample s = disordered();
    const RunConfig c = config();
    const CheckpointIdentity id = identity(s);
    TempDir dir;
    std::atomic<bool> stop{false};
    Recorder sink;
    sink.stop = &stop;
    sink.stop_at = 1200;
    const CheckpointPolicy p = policy(dir.path, id, &stop);
    std::filesystem::path good;
    try {
        run_loading(s, c, resolve_time_scale(s, c), sink, nullptr, &p);
        FAIL("the run was not stopped");
    } catch (const Interrupted& e) {
        good = e.checkpoint.path;
    }
    const std::string bytes = read_all(good);
    REQUIRE(refusal(s, c, good, id) == "(loaded)");
    const auto bad = dir.path / "bad.ckpt";

    write_all(bad, bytes.substr(0, bytes.size() - 1000));
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("truncated"));
    write_all(bad, bytes.substr(0, 20));
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("truncated"));
    write_all(bad, bytes + "x");
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("trailing bytes"));

    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;  // one bit in the payload
    write_all(bad, flipped);
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("corrupted") && Catch::Contains("checksum"));
    flipped = bytes;
    flipped[flipped.size() - 1] ^= 0x01;  // the very last byte
    write_all(bad, flipped);
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("corrupted"));
    flipped = bytes;
    flipped[8 + 4 + 4 + 3] ^= 0x01;  // a byte of the product text in the header
    write_all(bad, flipped);
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("header checksum"));

    std::string format = bytes;
    format[8] = 9;  // the format version field
    write_all(bad, format);
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("format version 9"));
    write_all(bad, "not a checkpoint at all, but long enough to have a header");
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("not a rockdem checkpoint"));
    CHECK_THAT(refusal(s, c, dir.path / "missing.ckpt", id), Catch::Contains("cannot be read"));

    // Well-formed files that belong elsewhere: rewritten through the file API so that the
    // checksums are right and only the identity differs.
    checkpoint::CheckpointContents contents = checkpoint::read_checkpoint_file(good);
    auto rewrite = [&](auto change) {
        CheckpointHeader h = contents.header;
        change(h);
        checkpoint::write_checkpoint_file(bad, h, contents.payload);
    };
    rewrite([](CheckpointHeader& h) { h.product = "rockdem 0.0.1 commit 0000000 built GNU 9 Debug"; });
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("another binary") && Catch::Contains("rockdem 0.0.1"));
    rewrite([](CheckpointHeader&) {});
    CHECK(refusal(s, c, bad, id) == "(loaded)");  // the rewrite itself is sound
    CHECK_THAT(refusal(s, c, bad, identity(s, 43)), Catch::Contains("another configuration"));
    const Sample other = disordered(6);
    CHECK_THAT(refusal(other, c, bad, identity(other)), Catch::Contains("another sample"));
    CHECK_THAT(refusal(s, config(1), bad, id), Catch::Contains("written with 2 threads, the run has 1"));
    rewrite([](CheckpointHeader& h) { h.breaks += 1; });
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("disagrees with its state"));
    // A payload cut short of a section (checksums recomputed) is refused by the section's name.
    contents.payload.resize(contents.payload.size() / 2);
    rewrite([](CheckpointHeader&) {});
    CHECK_THAT(refusal(s, c, bad, id), Catch::Contains("section"));
}

TEST_CASE("checkpoint files are written atomically: no temporary file stays behind", "[checkpoint]") {
    const Sample s = disordered();
    const RunConfig c = config();
    TempDir dir;
    Recorder sink;
    const CheckpointPolicy p = policy(dir.path, identity(s), nullptr, 1000);
    run_loading(s, c, resolve_time_scale(s, c), sink, nullptr, &p);
    REQUIRE(!sink.checkpoints.empty());
    for (const auto& entry : std::filesystem::directory_iterator(dir.path))
        CHECK(entry.path().extension() == ".ckpt");
    // Writing into a directory that does not exist fails loudly instead of losing the checkpoint.
    CheckpointPolicy nowhere = policy(dir.path / "absent", identity(s), nullptr, 100);
    Recorder sink2;
    CHECK_THROWS_WITH(run_loading(s, c, resolve_time_scale(s, c), sink2, nullptr, &nowhere),
                      Catch::Contains("checkpoint: cannot create"));
}
