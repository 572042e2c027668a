// prepare_sample: deposition (§2.2) → trimming → bonding (§2.3) → figures.
#include <chrono>
#include <stdexcept>

#include "rockdem/config_rules.hpp"
#include "rockdem/prepare.hpp"
#include "sample/bonding.hpp"
#include "sample/deposition.hpp"

namespace rockdem {

Sample prepare_sample(const SampleParams& sample, const BeamParams& beams, uint64_t seed, const ProgressFn& progress,
                      const CancelFlag* cancel) {
    return prepare_sample(sample, beams, seed, DepositionControls{}, progress, cancel);
}

Sample prepare_sample(const SampleParams& sample, const BeamParams& beams, uint64_t seed,
                      const DepositionControls& controls, const ProgressFn& progress, const CancelFlag* cancel) {
    const auto start = std::chrono::steady_clock::now();
    RunConfig config;
    config.seed = seed;
    config.sample = sample;
    config.beams = beams;
    require_valid(config);
    Deposition deposition(sample, deposition_contact_params(sample), seed, controls);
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
