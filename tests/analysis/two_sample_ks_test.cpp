// Two-sample Kolmogorov–Smirnov test (analysis/two_sample_ks.hpp) against its textbook values.
#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "analysis/two_sample_ks.hpp"

using namespace rockdem::analysis;

TEST_CASE("Kolmogorov survival function: the classic critical values", "[analysis][ks]") {
    // Q_KS(1.358) = 0.05 and Q_KS(1.628) = 0.01 (the tabulated 5 % and 1 % points).
    CHECK(kolmogorov_survival(1.3581) == Approx(0.05).margin(2e-4));
    CHECK(kolmogorov_survival(1.6276) == Approx(0.01).margin(1e-4));
    CHECK(kolmogorov_survival(0.0) == 1.0);
    CHECK(kolmogorov_survival(5.0) < 1e-20);
}

TEST_CASE("two-sample KS: distance of the empirical CDFs, ties stepped together", "[analysis][ks]") {
    const std::vector<double> a{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, b{11, 12, 13, 14, 15, 16, 17, 18, 19, 20};
    const TwoSampleKs apart = two_sample_ks(a, b);
    CHECK(apart.D == 1.0);
    CHECK(apart.p < 1e-3);
    CHECK(two_sample_ks(a, a).D == 0.0);
    CHECK(two_sample_ks(a, a).p == 1.0);
    // Sizes are integers: after the value 1, F_a = 3/4 and F_b = 1/4.
    const std::vector<double> c{1, 1, 1, 2}, d{1, 2, 2, 2};
    CHECK(two_sample_ks(c, d).D == Approx(0.5));
    CHECK_THROWS_AS(two_sample_ks(std::vector<double>{}, d), std::invalid_argument);
}

TEST_CASE("two-sample KS tells one distribution from a shifted one", "[analysis][ks]") {
    std::mt19937_64 rng(7);
    std::exponential_distribution<double> exp1(1.0), exp2(1.0 / 1.3);
    std::vector<double> x, y, z;
    for (int k = 0; k < 2000; ++k) {
        x.push_back(exp1(rng));
        y.push_back(exp1(rng));
        z.push_back(exp2(rng));
    }
    CHECK(two_sample_ks(x, y).p > 0.05);
    CHECK(two_sample_ks(x, z).p < 1e-6);
    CHECK(two_sample_ks(x, y).n_a == 2000);
}
