// The stiffness-based Δt bound of docs/model.md §5.4 and the affine wave-speed estimate used for
// the platen ramp (§6.2) and the physical time mode (§6.5).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "beam/beam_kernel.hpp"
#include "contact/hertz_mindlin.hpp"
#include "neighbor/hierarchical_grid.hpp"
#include "rockdem/simulation.hpp"

namespace rockdem {

namespace {
constexpr double kPi = 3.14159265358979323846;

struct BondGeometry {
    double L0, r_b;
};

BondGeometry bond_geometry(const Sample& s, const Bond& b, const BeamParams& params) {
    const double L0 = b.rest_length > 0 ? b.rest_length : norm(s.position[b.j] - s.position[b.i]);
    const double r_b = b.radius > 0 ? b.radius : params.radius_factor * std::min(s.radius[b.i], s.radius[b.j]);
    return {L0, r_b};
}

void check_bonds(const Sample& s) {
    for (const Bond& b : s.bonds)
        if (b.i < 0 || b.j < 0 || static_cast<std::size_t>(std::max(b.i, b.j)) >= s.size() || b.i == b.j)
            throw std::invalid_argument("sample.bonds: bad pair (" + std::to_string(b.i) + ", " + std::to_string(b.j) + ")");
}
}  // namespace

double stable_time_step(const Sample& sample, const BeamParams& beams, const ContactParams& contacts, double factor) {
    check_bonds(sample);
    const std::size_t n = sample.size();
    if (n == 0) throw std::invalid_argument("stable_time_step: empty sample");
    std::vector<double> k_t(n, 0.0), k_r(n, 0.0);
    const double E = beams.youngs_modulus, G = E / (2 * (1 + beams.poisson));
    std::vector<CandidatePair> bonded;
    for (const Bond& b : sample.bonds) {
        const auto g = bond_geometry(sample, b, beams);
        const double A = kPi * g.r_b * g.r_b, I = kPi * std::pow(g.r_b, 4) / 4, J = 2 * I;
        const double kt = E * A / g.L0 + 12 * E * I / std::pow(g.L0, 3);
        const double kr = 4 * E * I / g.L0 + G * J / g.L0;
        k_t[b.i] += kt;
        k_t[b.j] += kt;
        k_r[b.i] += kr;
        k_r[b.j] += kr;
        bonded.push_back({std::min(b.i, b.j), std::max(b.i, b.j)});
    }
    // Unbonded overlapping pairs (k_n = 2E* √(R_eff ξ), k_t,c = 8G* √(R_eff ξ)).
    HierarchicalGrid grid;
    std::vector<CandidatePair> pairs;
    grid.find(sample.position, sample.radius, 0.0, ExcludedPairs(bonded), pairs);
    const double e_star = contacts.youngs_modulus / (2 * (1 - contacts.poisson * contacts.poisson));
    const double g_star = contact::mindlin_g_star(contacts.youngs_modulus, contacts.poisson);
    for (const CandidatePair& c : pairs) {
        const double ri = sample.radius[c.i], rj = sample.radius[c.j];
        const double xi = ri + rj - norm(sample.position[c.j] - sample.position[c.i]);
        if (xi <= 0) continue;
        const double a = std::sqrt(ri * rj / (ri + rj) * xi);
        const double kn = 2 * e_star * a, ktc = 8 * g_star * a;
        k_t[c.i] += kn;
        k_t[c.j] += kn;
        k_r[c.i] += ktc * ri * ri;
        k_r[c.j] += ktc * rj * rj;
    }
    double bound = 1e300;
    for (std::size_t p = 0; p < n; ++p) {
        const double m = 4.0 / 3.0 * kPi * std::pow(sample.radius[p], 3);  // ρ = 1: Δt scales with √ρ
        const double I = 0.4 * m * sample.radius[p] * sample.radius[p];
        if (k_t[p] > 0) bound = std::min(bound, std::sqrt(m / k_t[p]));
        if (k_r[p] > 0) bound = std::min(bound, std::sqrt(I / k_r[p]));
    }
    if (bound >= 1e300) throw std::invalid_argument("stable_time_step: sample has neither beams nor contacts");
    return factor * bound;
}

double estimated_wave_speed(const Sample& sample, const BeamParams& beams, double density) {
    check_bonds(sample);
    // Affine (Voigt) bound on the P-wave modulus of the beam network under a uniform strain ε_zz:
    // M V = Σ_b [k_a (L0 n_z²)² + k_s (L0 n_z)² (1 − n_z²)], k_s = 12 E I/L0³; with ρ_eff V = Σ m
    // the volume cancels in c_L² = M/ρ_eff. Non-affine relaxation makes the true c_L smaller.
    const double E = beams.youngs_modulus;
    double stiffness = 0, mass = 0;
    for (const Bond& b : sample.bonds) {
        const auto g = bond_geometry(sample, b, beams);
        const Vec3 d = sample.position[b.j] - sample.position[b.i];
        const double nz = d.z / norm(d);
        const double ka = E * kPi * g.r_b * g.r_b / g.L0;
        const double ks = 12 * E * kPi * std::pow(g.r_b, 4) / 4 / std::pow(g.L0, 3);
        stiffness += ka * std::pow(g.L0 * nz * nz, 2) + ks * g.L0 * g.L0 * nz * nz * (1 - nz * nz);
    }
    for (std::size_t p = 0; p < sample.size(); ++p) mass += 4.0 / 3.0 * kPi * density * std::pow(sample.radius[p], 3);
    if (!(stiffness > 0) || !(mass > 0)) throw std::invalid_argument("estimated_wave_speed: sample has no beams");
    return std::sqrt(stiffness / mass);
}

}  // namespace rockdem
