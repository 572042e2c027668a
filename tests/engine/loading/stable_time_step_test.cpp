// The stiffness-based time step bound of docs/model.md §5.4, by hand for one bonded pair.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "rockdem/simulation.hpp"

using namespace rockdem;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST_CASE("stable time step of a bonded pair matches section 5.4 by hand", "[loading][time_step]") {
    Sample s;
    s.position = {{0, 0, 0}, {2, 0, 0}};
    s.radius = {1, 1};
    s.bonds = {{0, 1, 2, 1}};
    const double E = 1, G = 1 / 2.6, r = 1, L = 2;
    const double A = kPi * r * r, I = kPi * std::pow(r, 4) / 4, J = 2 * I;
    const double m = 4.0 / 3.0 * kPi, Ip = 0.4 * m;
    const double kt = E * A / L + 12 * E * I / (L * L * L), kr = 4 * E * I / L + G * J / L;
    const double bound = std::min(std::sqrt(m / kt), std::sqrt(Ip / kr));
    CHECK(stable_time_step(s, BeamParams{}, ContactParams{}, 0.3) == Approx(0.3 * bound).epsilon(1e-12));
    CHECK(stable_time_step(s, BeamParams{}, ContactParams{}, LoadingParams{}.dt_factor) ==
          Approx(0.6 * bound).epsilon(1e-12));
}
