// The spread of one quantity over the runs of an ensemble: closed-form values.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "analysis/sample_spread.hpp"

using namespace rockdem::analysis;

TEST_CASE("the spread over samples is the mean, sd, median and range of the finite values", "[analysis][spread]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> v{4, nan, 1, 3, 2, std::numeric_limits<double>::infinity()};
    const auto s = sample_spread(v);
    CHECK(s.runs == 4);
    CHECK(s.mean == Approx(2.5));
    CHECK(s.sd == Approx(std::sqrt(5.0 / 3.0)));   // sample sd of 1, 2, 3, 4
    CHECK(s.median == Approx(2.5));
    CHECK(s.min == 1);
    CHECK(s.max == 4);
    CHECK(finite_median(std::vector<double>{5, nan, 1, 2}) == Approx(2));
    const auto one = sample_spread(std::vector<double>{0.7});
    CHECK(one.runs == 1);
    CHECK(one.mean == Approx(0.7));
    CHECK(std::isnan(one.sd));
    const auto none = sample_spread(std::vector<double>{nan});
    CHECK(none.runs == 0);
    CHECK(std::isnan(none.mean));
}
