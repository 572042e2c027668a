// The hierarchical grid and the Verlet list against the brute-force oracle (docs/model.md §4.5).
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "neighbor/brute_force_search.hpp"
#include "neighbor/hierarchical_grid.hpp"
#include "neighbor/verlet_list.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace rockdem;

namespace {

struct Cloud {
    std::vector<Vec3> x;
    std::vector<double> r;
};

/// n spheres with log-uniform radii on [1, 20] in a box whose solid fraction is about `phi`,
/// so that there are many touching and near pairs of every size combination.
Cloud random_cloud(std::size_t n, double phi, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    Cloud c;
    double volume = 0;
    for (std::size_t k = 0; k < n; ++k) {
        c.r.push_back(std::exp(u(rng) * std::log(20.0)));
        volume += 4.0 / 3.0 * M_PI * std::pow(c.r.back(), 3);
    }
    const double side = std::cbrt(volume / phi);
    for (std::size_t k = 0; k < n; ++k) c.x.push_back({u(rng) * side, u(rng) * side, 0.5 * u(rng) * side});
    return c;
}

}  // namespace

TEST_CASE("hierarchical grid finds exactly the brute-force pairs (radius ratio 20)", "[engine][neighbor]") {
    const double skin = GENERATE(0.0, 0.5, 3.0);
    const uint64_t seed = GENERATE(1u, 2u, 3u);
    const Cloud c = random_cloud(2500, 0.3, seed);
    HierarchicalGrid grid;
    BruteForceSearch brute;
    std::vector<CandidatePair> a, b;
    grid.find(c.x, c.r, skin, {}, a);
    brute.find(c.x, c.r, skin, {}, b);
    INFO("skin " << skin << " seed " << seed << ": grid " << a.size() << " brute " << b.size());
    CHECK(grid.levels() == 5);  // 1:20 spans levels [1,2) [2,4) [4,8) [8,16) [16,20]
    REQUIRE(b.size() > 2000);   // the test really has pairs
    CHECK(a == b);
}

TEST_CASE("excluded pairs are never reported by either search", "[engine][neighbor]") {
    const Cloud c = random_cloud(1500, 0.3, 7);
    BruteForceSearch brute;
    std::vector<CandidatePair> all;
    brute.find(c.x, c.r, 0.5, {}, all);
    REQUIRE(all.size() > 100);
    std::vector<CandidatePair> banned;
    for (std::size_t k = 0; k < all.size(); k += 3) banned.push_back({all[k].j, all[k].i});  // reversed order
    const ExcludedPairs excluded(banned);
    std::vector<CandidatePair> a, b;
    HierarchicalGrid grid;
    grid.find(c.x, c.r, 0.5, excluded, a);
    brute.find(c.x, c.r, 0.5, excluded, b);
    CHECK(a == b);
    CHECK(a.size() == all.size() - banned.size());
    for (const auto& p : a) CHECK_FALSE(excluded.contains(p.i, p.j));
}

TEST_CASE("Verlet list stays complete until particles move more than skin/2", "[engine][neighbor]") {
    Cloud c = random_cloud(2000, 0.35, 11);
    const double skin = 1.0;
    VerletList list(std::make_unique<HierarchicalGrid>(), skin);
    REQUIRE(list.update(c.x, c.r));
    std::vector<int> history(list.pairs().size());
    for (std::size_t k = 0; k < history.size(); ++k) history[k] = static_cast<int>(k) + 1;
    const std::vector<CandidatePair> first(list.pairs().begin(), list.pairs().end());

    // Move everyone by just under skin/2 in random directions: no rebuild, still complete.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g(0, 1);
    const Cloud start = c;
    for (auto& p : c.x) {
        Vec3 d{g(rng), g(rng), g(rng)};
        p += (0.499 * skin / norm(d)) * d;
    }
    CHECK_FALSE(list.update(c.x, c.r));
    BruteForceSearch brute;
    std::vector<CandidatePair> touching;
    brute.find(c.x, c.r, 0.0, {}, touching);
    REQUIRE(touching.size() > 100);
    for (const auto& p : touching) CHECK(std::binary_search(list.pairs().begin(), list.pairs().end(), p));

    // One particle moves past skin/2: rebuild, and carry() keeps the values of surviving pairs.
    c.x[17] = start.x[17] + Vec3{0.6 * skin, 0, 0};
    REQUIRE(list.update(c.x, c.r));
    CHECK(list.builds() == 2);
    list.carry(history);
    REQUIRE(history.size() == list.pairs().size());
    for (std::size_t k = 0; k < history.size(); ++k) {
        const auto it = std::lower_bound(first.begin(), first.end(), list.pairs()[k]);
        const bool survived = it != first.end() && *it == list.pairs()[k];
        CHECK(history[k] == (survived ? int(it - first.begin()) + 1 : 0));
    }
}

TEST_CASE("Verlet list excludes bonded pairs and lists them again once allowed", "[engine][neighbor]") {
    const Cloud c = random_cloud(800, 0.35, 13);
    BruteForceSearch brute;
    std::vector<CandidatePair> touching;
    brute.find(c.x, c.r, 0.0, {}, touching);
    REQUIRE(touching.size() > 20);
    VerletList list(std::make_unique<HierarchicalGrid>(), 0.5);
    list.set_excluded(ExcludedPairs(touching));
    REQUIRE(list.update(c.x, c.r));
    for (const auto& p : touching) CHECK_FALSE(std::binary_search(list.pairs().begin(), list.pairs().end(), p));
    const std::size_t before = list.pairs().size();
    std::vector<double> springs(before, 1.5);

    const CandidatePair broken = touching[touching.size() / 2];
    list.allow(broken.j, broken.i);
    REQUIRE(list.update(c.x, c.r));  // changed without a rebuild
    CHECK(list.builds() == 1);
    CHECK(list.pairs().size() == before + 1);
    CHECK(std::binary_search(list.pairs().begin(), list.pairs().end(), broken));
    CHECK(std::is_sorted(list.pairs().begin(), list.pairs().end()));
    list.carry(springs);
    for (std::size_t k = 0; k < springs.size(); ++k)
        CHECK(springs[k] == (list.pairs()[k] == broken ? 0.0 : 1.5));
    CHECK_FALSE(list.update(c.x, c.r));
}

TEST_CASE("hierarchical grid output does not depend on the thread count", "[engine][neighbor]") {
    // Above 8192 spheres the grid searches with all threads; the output must stay sorted and
    // equal to the single-thread result and to the oracle.
    const Cloud c = random_cloud(9000, 0.3, 21);
    HierarchicalGrid grid;
    std::vector<CandidatePair> multi, single, brute_pairs;
    grid.find(c.x, c.r, 0.5, {}, multi);
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    grid.find(c.x, c.r, 0.5, {}, single);
    omp_set_num_threads(threads);
#else
    grid.find(c.x, c.r, 0.5, {}, single);
#endif
    BruteForceSearch brute;
    brute.find(c.x, c.r, 0.5, {}, brute_pairs);
    CHECK(multi == single);
    CHECK(multi == brute_pairs);
}

TEST_CASE("Verlet list window form lists exactly the in-reach pairs of the window with a moving member",
          "[engine][neighbor]") {
    // The deposition's form (sleeping spheres are frozen): search a window of the particles and
    // keep only pairs with a moving member; ids stay those of the full arrays.
    const Cloud c = random_cloud(1500, 0.35, 17);
    const double skin = 0.7;
    std::vector<uint8_t> moving(c.x.size(), 0);
    std::vector<int32_t> window, movers;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        if (i % 3 == 0) {
            moving[i] = 1;
            movers.push_back(static_cast<int32_t>(i));
        }
        if (i % 3 != 2 || i % 7 == 0) window.push_back(static_cast<int32_t>(i));
    }
    VerletList list(std::make_unique<HierarchicalGrid>(), skin);
    REQUIRE(list.needs_rebuild(c.x, movers));
    list.rebuild(c.x, c.r, window, moving);
    BruteForceSearch brute;
    std::vector<CandidatePair> all;
    brute.find(c.x, c.r, skin, {}, all);
    std::vector<uint8_t> in_window(c.x.size(), 0);
    for (int32_t i : window) in_window[i] = 1;
    std::vector<CandidatePair> expected;
    for (const auto& p : all)
        if (in_window[p.i] && in_window[p.j] && (moving[p.i] || moving[p.j])) expected.push_back(p);
    REQUIRE(expected.size() > 100);
    CHECK(std::vector<CandidatePair>(list.pairs().begin(), list.pairs().end()) == expected);
    // Only movers are watched: a non-mover far off does not trigger a rebuild, movers do once
    // their two largest displacements sum to more than the skin.
    Cloud moved = c;
    moved.x[1] += Vec3{10 * skin, 0, 0};
    CHECK_FALSE(list.needs_rebuild(moved.x, movers));
    moved.x[3] += Vec3{0.9 * skin, 0, 0};
    CHECK_FALSE(list.needs_rebuild(moved.x, movers));
    moved.x[6] += Vec3{0, 0.11 * skin, 0};
    CHECK(list.needs_rebuild(moved.x, movers));
    // A mover that stops (falls asleep) keeps its displacement in the test until the rebuild.
    moved.x[6] = c.x[6];
    CHECK_FALSE(list.needs_rebuild(moved.x, movers));
    moved.x[9] += Vec3{0, 0, 0.2 * skin};
    list.retire(moved.x, 9);
    std::vector<int32_t> still(movers.begin(), movers.end());
    std::erase(still, 9);
    CHECK(list.needs_rebuild(moved.x, still));
    list.rebuild(moved.x, c.r, window, moving);
    CHECK_FALSE(list.needs_rebuild(moved.x, still));
}

TEST_CASE("Grid search with moving flags lists the in-reach pairs with a moving member, as the filtered oracle",
          "[engine][neighbor]") {
    const Cloud c = random_cloud(2000, 0.35, 23);
    std::vector<uint8_t> moving(c.x.size(), 0);
    for (std::size_t i = 0; i < c.x.size(); ++i) moving[i] = (i * 7919) % 5 == 0;
    HierarchicalGrid grid;
    std::vector<CandidatePair> found, all, expected;
    grid.find_moving(c.x, c.r, 0.6, moving, found);
    BruteForceSearch brute;
    brute.find(c.x, c.r, 0.6, {}, all);
    for (const auto& p : all)
        if (moving[p.i] || moving[p.j]) expected.push_back(p);
    REQUIRE(expected.size() > 100);
    REQUIRE(expected.size() < all.size());
    CHECK(found == expected);
    // The oracle's default form (find, then filter) agrees too.
    std::vector<CandidatePair> filtered;
    brute.find_moving(c.x, c.r, 0.6, moving, filtered);
    CHECK(filtered == expected);
}
