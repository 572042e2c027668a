// prepare_sample: deposition (§2.2) → trimming → bonding (§2.3) → figures.
#include <chrono>
#include <stdexcept>

#include "rockdem/prepare.hpp"
#include "sample/bonding.hpp"
#include "sample/deposition.hpp"

namespace rockdem {

namespace {
constexpr double kDepositionDamping = 25.0;
constexpr double kDepositionYoungsModulus = 1.0;
}  // namespace

Sample prepare_sample(const SampleParams& sample, const BeamParams& beams, uint64_t seed, const ProgressFn& progress,
                      const CancelFlag* cancel) {
    const auto start = std::chrono::steady_clock::now();
    if (sample.deposition.method != "dynamic")
        throw std::invalid_argument("sample.deposition.method = \"" + sample.deposition.method +
                                    "\" is not available (valid: \"dynamic\")");
    // Deposition contacts use the §4 material with the deposition friction μ_dep and the
    // dissipative constant calibrated as §4.2 asks: A = 25 τ0 gives e ≈ 0.5 for a head-on
    // collision of two R̄ = 5 spheres at 1e-3 R_min/τ0 (tests/engine/contact; A = 10 gives 0.73,
    // and the piles then take several times longer to come to rest).
    // The grain stiffness is pinned at E_p = E_b = 1 here, not taken from the loading's
    // calibrated contacts.youngs_modulus (README "Calibration"): the deposition only needs a
    // packing with small overlaps (§2.2: ≈ 0.6 % strain at the bottom), A = 25 was calibrated for
    // this stiffness, and a 20× stiffer contact would cut Δt_dep by 20^(2/5) ≈ 3.3 for the same
    // geometry. The packing is bonded stress-free (§2.3), so its overlaps do not enter the solid.
    ContactParams contacts;
    contacts.youngs_modulus = kDepositionYoungsModulus;
    contacts.friction = sample.deposition.friction;
    contacts.damping = kDepositionDamping;
    Deposition deposition(sample, contacts, seed);
    auto on_step = [&](int64_t step, double fraction) {
        if (progress) progress(Progress{Phase::preparing, step, 0.0, fraction});
    };
    Packing packing = deposition.run(on_step, cancel);

    if (cancel && cancel->load()) throw Cancelled();
    if (progress) progress(Progress{Phase::bonding, packing.steps, 0.0, 0.0});
    Sample out;
    out.position = std::move(packing.position);
    out.radius = std::move(packing.radius);
    out.diameter = sample.diameter();
    out.height = sample.height();
    // Gravity off and beams created in the same instant: the solid is stress-free (§2.3 item 1).
    BondingResult bonding = bond_particles(out.position, out.radius, beams, sample.radius_mode);
    out.bonds = std::move(bonding.bonds);
    if (progress) progress(Progress{Phase::bonding, packing.steps, 0.0, 1.0});

    measure_sample(out, sample);
    SampleFigures& f = out.figures;
    f.triangulation_edges = bonding.triangulation_edges;
    f.added_contacts = bonding.added_contacts;
    f.deposition_steps = packing.steps;
    f.relaxed = packing.relaxed;
    f.inserted = packing.inserted;
    f.method = "dynamic";
    f.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace rockdem
