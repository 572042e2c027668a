#pragma once
// Hand-built bonded samples for the loading tests: simple-cubic lattices of spheres bonded
// along the lattice edges, perfect (closed-form response) or jittered and polydisperse.
#include <cmath>
#include <random>

#include "rockdem/sample.hpp"

namespace rockdem::testing {

struct LatticeSpec {
    int nx = 4, ny = 4, nz = 12;
    double spacing = 2.2;          ///< lattice constant a
    double r_min = 1, r_max = 1;   ///< radii uniform in [r_min, r_max]
    double jitter = 0;             ///< uniform position noise amplitude
    uint64_t seed = 1;
};

/// Bonds along x, y and z edges; the container diameter is chosen so that π D²/4 equals the
/// lattice cross-section nx·ny·a² (then σ = F/A0 is the stress on the lattice columns).
inline Sample lattice_sample(const LatticeSpec& c) {
    std::mt19937_64 rng(c.seed);
    std::uniform_real_distribution<double> jitter(-c.jitter, c.jitter), radius(c.r_min, c.r_max);
    Sample s;
    auto id = [&](int i, int j, int k) { return (k * c.ny + j) * c.nx + i; };
    for (int k = 0; k < c.nz; ++k)
        for (int j = 0; j < c.ny; ++j)
            for (int i = 0; i < c.nx; ++i) {
                s.position.push_back({c.spacing * i + jitter(rng), c.spacing * j + jitter(rng),
                                      c.spacing * k + jitter(rng)});
                s.radius.push_back(radius(rng));
            }
    for (int k = 0; k < c.nz; ++k)
        for (int j = 0; j < c.ny; ++j)
            for (int i = 0; i < c.nx; ++i) {
                if (i + 1 < c.nx) s.bonds.push_back({id(i, j, k), id(i + 1, j, k)});
                if (j + 1 < c.ny) s.bonds.push_back({id(i, j, k), id(i, j + 1, k)});
                if (k + 1 < c.nz) s.bonds.push_back({id(i, j, k), id(i, j, k + 1)});
            }
    s.diameter = std::sqrt(4 * c.nx * c.ny * c.spacing * c.spacing / 3.14159265358979323846);
    double top = 0;
    for (std::size_t p = 0; p < s.size(); ++p) top = std::max(top, s.position[p].z + s.radius[p]);
    s.height = top;
    return s;
}

}  // namespace rockdem::testing
