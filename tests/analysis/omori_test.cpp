// Omori–Utsu sequences with a known p, c and K: the stacked maximum-likelihood fit and its
// errors, the stacked rate, and the aftershock/foreshock sequences cut from a catalogue.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "analysis/omori.hpp"
#include "precursor_catalogues.hpp"

using namespace rockdem::analysis;

namespace {
std::vector<OmoriSequence> draw_stack(int sequences, double K, double p, double c, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> T(500, 5000);
    std::vector<OmoriSequence> out;
    for (int j = 0; j < sequences; ++j) out.push_back(test::draw_sequence(K, p, c, T(rng), rng));
    return out;
}
}  // namespace

TEST_CASE("the Omori integral is the closed form and continuous through p = 1", "[analysis][omori]") {
    CHECK(omori_integral(10, 2, 1.0) == Approx(std::log(6.0)));
    CHECK(omori_integral(10, 2, 2.0) == Approx(0.5 - 1.0 / 12));
    CHECK(omori_integral(10, 2, 1.0 + 1e-12) == Approx(std::log(6.0)).epsilon(1e-9));
    CHECK(omori_integral(10, 2, 0.0) == Approx(10.0));
}

TEST_CASE("stacked sequences of different lengths give back p, c and K within their errors", "[analysis][omori]") {
    std::mt19937_64 rng(21);
    const double K = 10, p = 1.2, c = 2.0;
    const auto seqs = draw_stack(300, K, p, c, rng);
    const auto f = fit_omori(seqs, 0.01, 5000);
    REQUIRE(f);
    INFO("p " << f->p << " ± " << f->p_err << ", c " << f->c << " ± " << f->c_err << ", K " << f->K << " ± " << f->K_err);
    CHECK(f->converged);
    CHECK_FALSE(f->c_at_bound);
    CHECK_FALSE(f->p_at_bound);
    CHECK(f->sequences == 300);
    CHECK(std::abs(f->p - p) < 3 * f->p_err);
    CHECK(std::abs(f->c - c) < 3 * f->c_err);
    CHECK(std::abs(f->K - K) < 3 * f->K_err);
    CHECK(f->p_err < 0.05);
    // The windows matter: claiming every sequence ran to 5000 steepens the law well beyond its error.
    auto stretched = seqs;
    for (auto& q : stretched) q.window = 5000;
    const auto g = fit_omori(stretched, 0.01, 5000);
    REQUIRE(g);
    CHECK(g->p - p > 3 * f->p_err);
    // The stacked rate is K/(τ + c)^p per main event.
    for (const auto& bin : stacked_rate(seqs, 0.1)) {
        if (bin.count < 50) continue;
        const double expected = K * omori_integral(bin.hi, c, p) - K * omori_integral(bin.lo, c, p);
        const double mean_rate = expected / (bin.hi - bin.lo);
        INFO("tau " << bin.tau << " rate " << bin.rate << " expected " << mean_rate);
        CHECK(std::abs(bin.rate - mean_rate) < 4 * bin.rate_err);
    }
}

TEST_CASE("a constant rate has no Omori decay: p ends at its lower bound and says so", "[analysis][omori]") {
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(0, 1000);
    std::vector<OmoriSequence> flat(50);
    for (auto& q : flat) {
        q.window = 1000;
        for (int k = 0; k < 40; ++k) q.tau.push_back(u(rng));
    }
    const auto f = fit_omori(flat, 0.01, 1000);
    REQUIRE(f);
    INFO("p " << f->p << " c " << f->c);
    CHECK(f->p_at_bound);
    CHECK(f->p < 0.1);
}

TEST_CASE("the Omori p error covers p at its nominal rate", "[analysis][omori]") {
    std::mt19937_64 rng(22);
    int inside = 0;
    const int trials = 60;
    for (int k = 0; k < trials; ++k) {
        const auto f = fit_omori(draw_stack(40, 10, 1.1, 5.0, rng), 0.01, 5000);
        REQUIRE(f);
        inside += std::abs(f->p - 1.1) <= f->p_err;
    }
    // 68 % expected; ±3σ of a binomial of 60 is ±18 %.
    CHECK(inside >= 0.50 * trials);
    CHECK(inside <= 0.87 * trials);
}

TEST_CASE("aftershock and foreshock sequences end at the neighbouring main events", "[analysis][omori]") {
    // main at [100, 110], events at 115 and 130 (and an uncounted one at 140), main at [200, 205], event 260.
    std::vector<SequenceEvent> ev = {{50, 52, false, true},  {100, 110, true, true}, {115, 116, false, true},
                                     {130, 131, false, true}, {140, 141, false, false}, {200, 205, true, true},
                                     {260, 262, false, true}};
    const auto after = aftershock_sequences(ev, 80);
    REQUIRE(after.size() == 2);
    CHECK(after[0].window == Approx(80));     // 110 + 80 = 190 < 200
    CHECK(after[0].tau == std::vector<double>{5, 20});
    CHECK(after[1].window == Approx(80));
    CHECK(after[1].tau == std::vector<double>{55});
    CHECK(after[0].main == 1);                // each sequence names its main event (to split by phase)
    CHECK(after[1].main == 5);
    const auto after_short = aftershock_sequences(ev, 1000);
    CHECK(after_short[0].window == Approx(90));  // ends at the next main event's start
    const auto fore = foreshock_sequences(ev, 1000);
    REQUIRE(fore.size() == 2);
    CHECK(fore[0].window == Approx(1000));
    CHECK(fore[0].tau == std::vector<double>{48});
    CHECK(fore[1].window == Approx(90));      // back to the previous main event's end
    CHECK(fore[1].tau == std::vector<double>{69, 84});
    CHECK(fore[1].main == 5);
}
