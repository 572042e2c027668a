// The calibrated defaults (docs/model.md §11, docs/calibration.md) on a real packing: a
// core cut from the N = 2000 peer sample, compressed with the default beams, breaking rule,
// damping and Δt, must show the paper's brittle life cycle — linear start, breaks before the
// peak, a peak, a drop of σ to about zero, and the stop rule (§6.4) ending the run on the drop
// rather than on a strain cap. Only the strain rate is raised (fewer steps; the test must stay
// fast); the full-rate figures are measured by bench_failure.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "rockdem/prepare.hpp"
#include "rockdem/peak.hpp"
#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {

struct CurveSink final : EventSink {
    std::vector<CurvePoint> curve;
    int64_t breaks = 0;
    void on_breaks(std::span<const BreakEvent> events) override { breaks += static_cast<int64_t>(events.size()); }
    void on_curve(const CurvePoint& p) override { curve.push_back(p); }
    void on_progress(const Progress&) override {}
};

/// The particles of `s` lying wholly inside the cylinder of diameter `d` and height `h` on the
/// axis (base z = 0), with the beams among them: a smaller specimen of the same packing.
Sample core_of(const Sample& s, double d, double h) {
    Sample c;
    std::unordered_map<int32_t, int32_t> index;
    for (std::size_t p = 0; p < s.size(); ++p) {
        const Vec3& x = s.position[p];
        if (std::hypot(x.x, x.y) + s.radius[p] > d / 2 || x.z + s.radius[p] > h) continue;
        index[static_cast<int32_t>(p)] = static_cast<int32_t>(c.size());
        c.position.push_back(x);
        c.radius.push_back(s.radius[p]);
    }
    for (const Bond& b : s.bonds) {
        const auto i = index.find(b.i), j = index.find(b.j);
        if (i == index.end() || j == index.end()) continue;
        Bond k = b;
        k.i = i->second;
        k.j = j->second;
        c.bonds.push_back(k);
    }
    c.diameter = d;
    c.height = h;
    return c;
}

}  // namespace

TEST_CASE("calibrated defaults: a core of the peer packing peaks, drops to zero and the stop rule ends the run",
          "[loading][calibration]") {
    const std::string dir = std::string(ROCKDEM_TEST_DATA_DIR) + "/";
    RunConfig config;  // the defaults under test
    const Sample core = core_of(load_sample(dir + "sample_2000.txt", dir + "bonds_2000.txt", config.beams), 120, 280);
    REQUIRE(core.size() > 300);
    REQUIRE(core.bonds.size() > 2 * core.size());
    config.threads = 1;
    config.loading.strain_rate_per_step = 6e-7;
    config.loading.curve_interval = 10;
    CurveSink sink;
    const LoadingResult r = run_loading(core, config, sink);
    REQUIRE(sink.curve.size() > 100);
    const auto peak = *std::max_element(sink.curve.begin(), sink.curve.end(),
                                        [](const CurvePoint& a, const CurvePoint& b) { return a.stress < b.stress; });
    double tail = 0;
    for (std::size_t k = sink.curve.size() - 20; k < sink.curve.size(); ++k) tail += sink.curve[k].stress / 20;
    INFO("particles " << core.size() << " beams " << core.bonds.size() << " steps " << r.steps << " stop "
                      << r.stop_reason << " first break " << r.first_break_strain << " peak " << r.peak_stress
                      << " at " << r.peak_strain << " breaks " << r.breaks << " tail " << tail);
    // Ended by the drop, not by 3 ε_c or the strain cap: σ really fell to about zero.
    CHECK(r.stop_reason == "stress_dropped");
    CHECK(std::fabs(tail) < 0.05 * peak.stress);
    // Breaking starts before the peak, and the peak is a real maximum (σ_c > 0, ε_c after the ramp).
    CHECK(r.first_break_strain > 0);
    CHECK(r.first_break_strain < r.peak_strain);
    CHECK(r.peak_step > r.time_scale.ramp_steps);
    // One peak: the engine's σ_c, ε_c and step are rockdem's definition (rockdem/peak.hpp)
    // applied to the curve points it emitted, so the store, the statistics and the page, which
    // read that curve, find the same numbers; the step is one of the curve's.
    PeakTracker tracker;
    for (const auto& c : sink.curve) tracker.push(c.step, c.strain, c.stress);
    REQUIRE(tracker.peak());
    CHECK(r.peak_step % config.loading.curve_interval == 0);
    CHECK(r.peak_step == tracker.peak()->step);
    CHECK(r.peak_stress == tracker.peak()->stress);
    CHECK(r.peak_strain == tracker.peak()->strain);
    // Linear start: elastic up to the first break (secant moduli at half and full first-break
    // strain agree within 5 %), and no early plateau: the secant modulus at the peak keeps
    // more than 0.45 of the initial one (measured 0.6; the paper's curve is nearly linear).
    auto at = [&](double eps) {
        return *std::find_if(sink.curve.begin(), sink.curve.end(), [&](const CurvePoint& p) { return p.strain >= eps; });
    };
    const CurvePoint half = at(r.first_break_strain / 2), first = at(r.first_break_strain);
    const double initial = half.stress / half.strain;
    CHECK(first.stress / first.strain == Approx(initial).epsilon(0.05));
    CHECK(r.peak_stress / r.peak_strain > 0.45 * initial);
    CHECK(sink.breaks == r.breaks);

    // The contrast that motivated the calibration: the old contact stiffness E_p = E_b on the
    // same core leaves the solid ductile — σ never falls to 5 % of σ_c before 3 ε_c.
    RunConfig soft = config;
    soft.contacts.youngs_modulus = 1;
    CurveSink soft_sink;
    const LoadingResult s = run_loading(core, soft, soft_sink);
    INFO("E_p = 1: stop " << s.stop_reason << " peak " << s.peak_stress << " at " << s.peak_strain);
    CHECK(s.stop_reason != "stress_dropped");
}
