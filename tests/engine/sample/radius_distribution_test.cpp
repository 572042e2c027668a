// The radius sampler (docs/model.md §1.1) against the paper's density in closed form.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "rockdem/prepare.hpp"
#include "sample/radius_distribution.hpp"

using namespace rockdem;

TEST_CASE("radii follow the paper's truncated form (Kolmogorov-Smirnov, alpha = 0.001)", "[engine][sample]") {
    SampleParams p;  // ratio 20, mode 5, sigma 0.56
    const std::size_t n = 40000;
    std::vector<double> r = sample_radii(p, 42, n);
    REQUIRE(r.size() == n);
    CHECK(*std::min_element(r.begin(), r.end()) >= 1.0);
    CHECK(*std::max_element(r.begin(), r.end()) <= 20.0);
    const RadiusDistribution target(p);
    std::sort(r.begin(), r.end());
    double d = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const double f = target.cdf(r[k]);
        d = std::max({d, f - double(k) / n, double(k + 1) / n - f});
    }
    // Critical value of the one-sample KS statistic at alpha = 0.001: 1.949/sqrt(n).
    CHECK(d < 1.949 / std::sqrt(double(n)));
}

TEST_CASE("the target density has its maximum at R-bar and integrates to 1", "[engine][sample]") {
    SampleParams p;
    const RadiusDistribution target(p);
    // The paper's form without 1/R: mode exactly at R̄ = 5.
    CHECK(target.density(5.0) > target.density(4.95));
    CHECK(target.density(5.0) > target.density(5.05));
    double integral = 0;
    const int steps = 200000;
    for (int k = 0; k < steps; ++k) {
        const double a = 1 + 19.0 * k / steps, b = 1 + 19.0 * (k + 1) / steps;
        integral += 0.5 * (target.density(a) + target.density(b)) * (b - a);
    }
    CHECK(integral == Approx(1.0).epsilon(1e-6));
    CHECK(target.cdf(20.0) == 1.0);
    CHECK(target.cdf(1.0) == 0.0);
}

TEST_CASE("radii are deterministic for a seed", "[engine][sample]") {
    SampleParams p;
    CHECK(sample_radii(p, 7, 1000) == sample_radii(p, 7, 1000));
    CHECK(sample_radii(p, 7, 1000) != sample_radii(p, 8, 1000));
}

TEST_CASE("bad radius parameters are rejected with the field name", "[engine][sample]") {
    SampleParams p;
    p.radius_sigma = 0;
    CHECK_THROWS_WITH(sample_radii(p, 1, 10), Catch::Contains("sample.radius_sigma"));
    p = SampleParams{};
    p.radius_ratio = 1;
    CHECK_THROWS_WITH(sample_radii(p, 1, 10), Catch::Contains("sample.radius_ratio"));
}
