// The burst projection against catalogues whose bursts are known by construction.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "analysis/burst_io.hpp"
#include "analysis/bursts.hpp"

using namespace rockdem::analysis;

namespace {
EventPoint ev(double t, double energy = 1, double x = 0, double y = 0, double z = 0, double strain = NAN) {
    return EventPoint{t, x, y, z, energy, strain};
}
}  // namespace

TEST_CASE("a gap of exactly tc starts a new burst but tc − 1 does not", "[analysis][bursts]") {
    // tc = 25: gaps 24 (join), 25 (split), 0 (same step: join), 26 (split).
    std::vector<EventPoint> e = {ev(100), ev(124), ev(149), ev(149), ev(149), ev(175)};
    auto b = find_bursts(e, 25);
    REQUIRE(b.size() == 3);
    CHECK(b[0].first_t == 100);
    CHECK(b[0].last_t == 124);
    CHECK(b[0].size == 2);
    CHECK(b[1].first_t == 149);
    CHECK(b[1].last_t == 149);
    CHECK(b[1].size == 3);
    CHECK(b[1].duration == 0);
    CHECK(b[2].size == 1);
    CHECK(b[2].first_t == 175);
}

TEST_CASE("several breaks in one step share a burst for any tc ≥ 1", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(7), ev(7), ev(7), ev(8), ev(9), ev(9)};
    auto one = find_bursts(e, 1);  // only equal times join
    REQUIRE(one.size() == 3);
    CHECK(one[0].size == 3);
    CHECK(one[1].size == 1);
    CHECK(one[2].size == 2);
    auto two = find_bursts(e, 2);
    REQUIRE(two.size() == 1);
    CHECK(two[0].size == 6);
    CHECK(two[0].duration == 2);
}

TEST_CASE("burst fields: energy sum, mean position, strain of the first break, waits", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(10, 1.5, 0, 0, 0, 0.001), ev(12, 2.5, 2, 4, 6, 0.002),
                                 ev(50, 3.0, 1, 1, 1, 0.003), ev(200, 4.0, 9, 8, 7, 0.004),
                                 ev(205, 1.0, 1, 2, 3, 0.005)};
    auto b = find_bursts(e, 10);
    REQUIRE(b.size() == 3);
    CHECK(b[0].index == 0);
    CHECK(b[0].energy == Approx(4.0));
    CHECK(b[0].x == Approx(1.0));
    CHECK(b[0].y == Approx(2.0));
    CHECK(b[0].z == Approx(3.0));
    CHECK(b[0].strain == 0.001);
    CHECK_FALSE(b[0].wait_before.has_value());
    CHECK(*b[0].wait_after == 50 - 12);
    CHECK(*b[1].wait_before == 38);
    CHECK(*b[1].wait_after == 150);
    CHECK(*b[2].wait_before == 150);
    CHECK_FALSE(b[2].wait_after.has_value());
    CHECK(b[2].duration == 5);
    CHECK(b[2].x == Approx(5.0));
    CHECK(b[2].strain == 0.004);
    CHECK_FALSE(b[2].phase.has_value());
}

TEST_CASE("events out of time order are sorted stably before grouping", "[analysis][bursts]") {
    std::vector<EventPoint> sorted = {ev(1, 1), ev(3, 2), ev(40, 3), ev(41, 4), ev(90, 5)};
    std::vector<EventPoint> shuffled = {sorted[3], sorted[0], sorted[4], sorted[2], sorted[1]};
    auto a = find_bursts(sorted, 5), b = find_bursts(shuffled, 5);
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a[k].first_t == b[k].first_t);
        CHECK(a[k].size == b[k].size);
        CHECK(a[k].energy == b[k].energy);
    }
}

TEST_CASE("a random catalogue is rebuilt exactly from its planted bursts", "[analysis][bursts]") {
    // Plant bursts: inside a burst consecutive gaps are drawn in [0, tc−1], between bursts in
    // [tc, 3tc]; the projection must return exactly the planted partition.
    std::mt19937_64 rng(11);
    const int64_t tc = 25;
    std::vector<EventPoint> e;
    std::vector<int64_t> planted_sizes;
    int64_t t = 0;
    for (int k = 0; k < 2000; ++k) {
        int64_t size = 1 + std::uniform_int_distribution<int64_t>(0, 9)(rng);
        planted_sizes.push_back(size);
        for (int64_t j = 0; j < size; ++j) {
            if (j > 0) t += std::uniform_int_distribution<int64_t>(0, tc - 1)(rng);
            e.push_back(ev(t, 1.0));
        }
        t += std::uniform_int_distribution<int64_t>(tc, 3 * tc)(rng);
    }
    auto b = find_bursts(e, tc);
    REQUIRE(b.size() == planted_sizes.size());
    for (std::size_t k = 0; k < b.size(); ++k) REQUIRE(b[k].size == planted_sizes[k]);
}

TEST_CASE("pre/post split at the peak step, first_t equal to it is post", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(10), ev(100), ev(200)};
    auto b = find_bursts(e, 5, Peak{100, 0.006, 1.0});
    CHECK(*b[0].phase == BurstPhase::pre);
    CHECK(*b[1].phase == BurstPhase::post);
    CHECK(*b[2].phase == BurstPhase::post);
}

TEST_CASE("find_bursts rejects tc ≤ 0 and returns nothing for no events", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(1)};
    CHECK_THROWS_AS(find_bursts(e, 0), std::invalid_argument);
    CHECK(find_bursts(std::span<const EventPoint>{}, 25).empty());
}

TEST_CASE("peak: the 1000-step moving average ignores a one-row spike and sits on a curve row", "[analysis][peak]") {
    // Triangle peaking at step 5000 (stress 1) plus a spike of 1.5 at step 2000; rows every 10.
    std::vector<CurveRow> c;
    for (int64_t s = 0; s <= 10000; s += 10) {
        double stress = 1 - std::abs(s - 5000) / 5000.0;
        if (s == 2000) stress = 1.5;
        c.push_back({s, s * 1e-6, stress});
    }
    auto p = find_peak(c, 1000);
    REQUIRE(p);
    // The two windows symmetric about the tip tie up to round-off; their middle rows are 4990, 5000.
    CHECK(std::abs(p->step - 5000) <= 10);
    CHECK(p->strain == Approx(1e-6 * static_cast<double>(p->step)));
    CHECK(p->stress == Approx(1 - 0.05).margin(0.002));  // mean of a triangle's tip over ±500
    auto raw = find_peak(c, 1);  // a one-step window is the raw maximum
    CHECK(raw->step == 2000);
    CHECK_THROWS_AS(find_peak(c, 0), std::invalid_argument);
    // Shorter than the window: no peak yet.
    CHECK_FALSE(find_peak(std::span<const CurveRow>(c.data(), 50), 1000).has_value());
    CHECK_FALSE(find_peak(std::span<const CurveRow>{}).has_value());
}

TEST_CASE("burst JSON and CSV carry every documented field, nulls for the missing", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(1, 2.0, 1, 2, 3), ev(100, 3.0)};
    auto b = find_bursts(e, 10);
    auto j = burst_to_json(b[0]);
    for (auto key : {"index", "first_t", "last_t", "size", "energy", "duration", "wait_before", "wait_after", "x",
                     "y", "z", "strain", "phase", "rg", "clusters"})
        CHECK(j.contains(key));
    CHECK(j["rg"].is_null());  // shapes only when asked for (add_burst_shapes)
    CHECK(j["clusters"].is_null());
    CHECK(j["wait_before"].is_null());
    CHECK(j["wait_after"] == 99);
    CHECK(j["strain"].is_null());
    CHECK(j["phase"].is_null());
    std::ostringstream os;
    write_bursts_csv(os, b);
    CHECK(os.str() ==
          "index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase,rg,clusters\n"
          "0,1,1,1,2,0,,99,1,2,3,,,,\n1,100,100,1,3,0,99,,0,0,0,,,,\n");
    add_burst_shapes(e, burst_labels(e, {.tc = 10}), b, 5.0);
    std::ostringstream shaped;
    write_bursts_csv(shaped, b);
    CHECK(shaped.str() ==
          "index,first_t,last_t,size,energy,duration,wait_before,wait_after,x,y,z,strain,phase,rg,clusters\n"
          "0,1,1,1,2,0,,99,1,2,3,,,0,1\n1,100,100,1,3,0,99,,0,0,0,,,0,1\n");
    CHECK(burst_to_json(b[0])["clusters"] == 1);
}
