// The onset of breaking: first break, 5th break and 0.5 % of the pre-peak breaks, on an event
// list whose first break is an outlier (through a stored run: tests/projection/run_onset_test.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "analysis/onset.hpp"

using namespace rockdem::analysis;

TEST_CASE("onset: the 5th break and 0.5 % of the pre-peak breaks stand beside an outlier first break",
          "[analysis][onset]") {
    std::vector<EventPoint> ev;
    ev.push_back({0, 0, 0, 0, 1, 1e-5});
    for (int k = 0; k < 999; ++k) ev.push_back({1.0 + k, 0, 0, 0, 1, 1e-3 + 1e-6 * k});
    // 1000 pre-peak breaks: 0.5 % of them is the 5th break.
    auto o = find_onset(std::span<const EventPoint>(ev).first(onset_breaks_needed(1000)), 1000);
    REQUIRE(o);
    CHECK(o->first_strain == 1e-5);
    CHECK(o->rank_strain == Approx(1e-3 + 3e-6));  // break 5 = bulk break 4
    CHECK(o->fraction_break == 5);
    // 10^5 pre-peak breaks: break 500.
    CHECK(onset_breaks_needed(100000) == 500);
    o = find_onset(ev, 100000);
    CHECK(o->fraction_break == 500);
    CHECK(o->fraction_strain == Approx(1e-3 + 498e-6));
    // Fewer breaks than the rank: unknown, not made up.
    o = find_onset(std::span<const EventPoint>(ev).first(3), 3);
    CHECK(o->first_strain == 1e-5);
    CHECK(std::isnan(o->rank_strain));
    CHECK(o->fraction_break == 1);
    CHECK(o->fraction_strain == 1e-5);
    // An imported catalogue has no strain: no onset.
    EventPoint unknown;
    CHECK_FALSE(find_onset(std::span<const EventPoint>(&unknown, 1), 1));
    CHECK_FALSE(find_onset({}, 0));
}
