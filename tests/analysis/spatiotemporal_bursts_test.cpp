// Bursts linked in space and time (BurstDefinition::rc) and the burst shapes (rg, clusters),
// against catalogues whose answer is known by construction.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "analysis/bursts.hpp"

using namespace rockdem::analysis;

namespace {
EventPoint ev(double t, double x, double y = 0, double z = 0, double energy = 1, double strain = NAN) {
    return EventPoint{t, x, y, z, energy, strain};
}

// Two cascades running at the same time 1000 apart: each a chain of breaks 3 steps and 2
// lengths apart, interleaved in time.
std::vector<EventPoint> two_simultaneous_cascades() {
    std::vector<EventPoint> e;
    for (int k = 0; k < 10; ++k) {
        e.push_back(ev(100 + 3 * k, 2.0 * k, 0, 0, 1.0));
        e.push_back(ev(101 + 3 * k, 1000 + 2.0 * k, 0, 0, 2.0));
    }
    return e;
}
}  // namespace

TEST_CASE("two simultaneous cascades far apart are one temporal burst and two under rc", "[analysis][bursts]") {
    const auto e = two_simultaneous_cascades();
    auto temporal = find_bursts(e, BurstDefinition{.tc = 10});
    REQUIRE(temporal.size() == 1);
    CHECK(temporal[0].size == 20);

    auto linked = find_bursts(e, BurstDefinition{.tc = 10, .rc = 100});
    REQUIRE(linked.size() == 2);
    // Numbered by their first break; each keeps its own fields.
    CHECK(linked[0].first_t == 100);
    CHECK(linked[0].last_t == 127);
    CHECK(linked[0].size == 10);
    CHECK(linked[0].energy == Approx(10.0));
    CHECK(linked[0].x == Approx(9.0));
    CHECK(linked[1].first_t == 101);
    CHECK(linked[1].last_t == 128);
    CHECK(linked[1].energy == Approx(20.0));
    CHECK(linked[1].x == Approx(1009.0));
    CHECK(linked[1].duration == 27);
    // Overlapping in time: the wait from the first's end to the second's start is negative.
    CHECK(*linked[1].wait_before == 101 - 127);

    // Shapes: each cascade is a chain of 10 points 2 apart (rg² = 4·(10²−1)/12 = 33), and the
    // temporal burst holds two clusters at any link between 2 and 1000.
    auto labels = burst_labels(e, {.tc = 10});
    add_burst_shapes(e, labels, temporal, 50.0);
    CHECK(*temporal[0].clusters == 2);
    CHECK(*temporal[0].rg == Approx(std::sqrt(500.0 * 500.0 + 33.0)));
    auto linked_labels = burst_labels(e, {.tc = 10, .rc = 100});
    add_burst_shapes(e, linked_labels, linked, 1.5);  // below the spacing: every break alone
    CHECK(*linked[0].rg == Approx(std::sqrt(33.0)));
    CHECK(*linked[0].clusters == 10);
    CHECK(*linked[1].clusters == 10);
}

TEST_CASE("a chain of breaks each within rc of the previous stays one burst, far from its start", "[analysis][bursts]") {
    // 200 breaks 5 steps apart, each 9 lengths from the last (rc = 10): the chain ends 1791 away
    // from its first break, yet stays one burst; with rc = 8 every link is broken.
    std::vector<EventPoint> e;
    for (int k = 0; k < 200; ++k) e.push_back(ev(5.0 * k, 9.0 * k, 0.5, -3));
    auto one = find_bursts(e, BurstDefinition{.tc = 6, .rc = 10});
    REQUIRE(one.size() == 1);
    CHECK(one[0].size == 200);
    auto apart = find_bursts(e, BurstDefinition{.tc = 6, .rc = 8});
    CHECK(apart.size() == 200);
    // The time link still applies: gaps of 5 ≥ tc = 5 split the chain.
    CHECK(find_bursts(e, BurstDefinition{.tc = 5, .rc = 10}).size() == 200);
}

TEST_CASE("a break linked to two open bursts merges them", "[analysis][bursts]") {
    // Two groups 40 apart grow towards each other; the break at x = 20 is within rc = 25 of both.
    std::vector<EventPoint> e = {ev(0, 0), ev(1, 40), ev(2, 3), ev(3, 37), ev(4, 20), ev(50, 0)};
    auto b = find_bursts(e, BurstDefinition{.tc = 5, .rc = 25});
    REQUIRE(b.size() == 2);
    CHECK(b[0].size == 5);
    CHECK(b[0].first_t == 0);
    CHECK(b[0].last_t == 4);
    CHECK(b[1].first_t == 50);
    // Without the bridge they stay two bursts.
    std::vector<EventPoint> no_bridge(e.begin(), e.begin() + 4);
    CHECK(find_bursts(no_bridge, BurstDefinition{.tc = 5, .rc = 25}).size() == 2);
}

TEST_CASE("only the breaks of the last tc link: an old break close by does not", "[analysis][bursts]") {
    // A burst stays open by breaks far away; a break next to its first break but more than tc
    // after it starts a new burst.
    std::vector<EventPoint> e = {ev(0, 0), ev(4, 8), ev(8, 16), ev(12, 24), ev(15, 1)};
    auto b = find_bursts(e, BurstDefinition{.tc = 5, .rc = 10});
    REQUIRE(b.size() == 2);
    CHECK(b[0].size == 4);
    CHECK(b[1].first_t == 15);
}

TEST_CASE("without rc, and with an rc larger than the sample, bursts are exactly the temporal ones", "[analysis][bursts]") {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 100);
    std::vector<EventPoint> e;
    double t = 0;
    for (int k = 0; k < 3000; ++k) {
        t += std::floor(std::uniform_real_distribution<double>(0, 40)(rng));
        e.push_back(ev(t, u(rng), u(rng), u(rng), u(rng), t * 1e-6));
    }
    const auto reference = find_bursts(e, 25.0, Peak{40000, 0.01, 1});
    const auto none = find_bursts(e, BurstDefinition{.tc = 25}, Peak{40000, 0.01, 1});
    const auto huge = find_bursts(e, BurstDefinition{.tc = 25, .rc = 1000}, Peak{40000, 0.01, 1});
    REQUIRE(reference.size() > 100);
    REQUIRE(none.size() == reference.size());
    REQUIRE(huge.size() == reference.size());
    for (std::size_t k = 0; k < reference.size(); ++k) {
        // Bit-identical without rc; with a huge rc the same partition (same sums in the same order).
        CHECK(none[k].first_t == reference[k].first_t);
        CHECK(none[k].size == reference[k].size);
        CHECK(none[k].energy == reference[k].energy);
        CHECK(none[k].x == reference[k].x);
        CHECK(none[k].wait_after == reference[k].wait_after);
        CHECK(none[k].phase == reference[k].phase);
        CHECK(huge[k].size == reference[k].size);
        CHECK(huge[k].energy == reference[k].energy);
        CHECK(huge[k].z == reference[k].z);
        CHECK(huge[k].wait_before == reference[k].wait_before);
    }
    // A finite rc splits some of them, and never joins breaks of different temporal bursts.
    const auto split = find_bursts(e, BurstDefinition{.tc = 25, .rc = 10});
    CHECK(split.size() > reference.size());
    int64_t total = 0;
    for (const auto& b : split) total += b.size;
    CHECK(total == 3000);
    const auto temporal_label = burst_labels(e, {.tc = 25});
    const auto split_label = burst_labels(e, {.tc = 25, .rc = 10});
    std::vector<int64_t> parent(split.size(), -1);
    for (std::size_t i = 0; i < e.size(); ++i) {
        auto& p = parent[static_cast<std::size_t>(split_label[i])];
        if (p < 0) p = temporal_label[i];
        REQUIRE(p == temporal_label[i]);
    }
}

TEST_CASE("the cluster count of a burst is its single-linkage count on a grid as on all pairs", "[analysis][bursts]") {
    // 400 breaks in one burst, in 6 well-separated blobs of radius 3 (centres 100 apart): 6
    // clusters at link 30, one at link 200, and with link 0.01 each break alone.
    std::mt19937_64 rng(9);
    std::normal_distribution<double> g(0, 1);
    std::vector<EventPoint> e;
    for (int k = 0; k < 400; ++k) {
        const int blob = k % 6;
        e.push_back(ev(k, 100.0 * blob + g(rng), 50.0 * (blob % 2) + g(rng), g(rng)));
    }
    auto b = find_bursts(e, 25.0);
    REQUIRE(b.size() == 1);
    const auto labels = burst_labels(e, {.tc = 25});
    add_burst_shapes(e, labels, b, 30.0);
    CHECK(*b[0].clusters == 6);
    add_burst_shapes(e, labels, b, 200.0);
    CHECK(*b[0].clusters == 1);
    add_burst_shapes(e, labels, b, 0.01);
    CHECK(*b[0].clusters == 400);
    add_burst_shapes(e, labels, b, std::nullopt);
    CHECK_FALSE(b[0].clusters.has_value());
    CHECK(b[0].rg.has_value());
}

TEST_CASE("bad rc, link or labels are refused", "[analysis][bursts]") {
    std::vector<EventPoint> e = {ev(1, 0), ev(2, 1)};
    CHECK_THROWS_AS(find_bursts(e, BurstDefinition{.tc = 5, .rc = 0}), std::invalid_argument);
    CHECK_THROWS_AS(find_bursts(e, BurstDefinition{.tc = 5, .rc = -1}), std::invalid_argument);
    CHECK_THROWS_AS(find_bursts(e, BurstDefinition{.tc = 5, .rc = INFINITY}), std::invalid_argument);
    auto b = find_bursts(e, 5.0);
    CHECK_THROWS_AS(add_burst_shapes(e, burst_labels(e, {.tc = 5}), b, 0.0), std::invalid_argument);
    const std::vector<int64_t> wrong = {0, 1};
    CHECK_THROWS_AS(add_burst_shapes(e, wrong, b, 1.0), std::invalid_argument);
}
