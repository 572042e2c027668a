#pragma once
// Hertz–Mindlin contacts during loading (docs/model.md §4.1–§4.3, §4.5): pairs that are not held
// by an intact beam — never-bonded neighbours and pairs whose beam broke — interact when they
// overlap. Candidates come from the Verlet list (bonded pairs excluded; a breaking beam's pair
// is allowed into the list in the step it breaks). Per-pair data (coefficients, ξ0 of formerly
// bonded pairs, tangential spring) is kept parallel to the list and carried over rebuilds.
// Forces go into the lanes' force buffers: fixed chunks of the sorted pair list, so the sum
// depends on the thread count only.
#include <cstdint>
#include <vector>

#include "beam/beam_set.hpp"
#include "checkpoint/checkpoint_file.hpp"
#include "contact/hertz_mindlin.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "neighbor/verlet_list.hpp"
#include "rockdem/params.hpp"

namespace rockdem {

class ContactStage {
public:
    /// Skin 0.5 R_min (§4.5). Bonded pairs of `beams` (all intact at construction) are excluded.
    ContactStage(const ParticleState& particles, const BeamSet& beams, const ContactParams& params,
                 double dt, double skin = 0.5);

    /// Neighbour stage: rebuilds the list when the skin is used up or pairs were allowed.
    void update_neighbors(const ParticleState& particles);
    /// The beam of (i, j) broke: the pair may touch from now on, with offset ξ0 (§4.1).
    void allow(int32_t i, int32_t j) { list_.allow(i, j); }
    /// Contact forces of lane `lane` into its force buffer.
    void forces_lane(ParticleState& particles, ForceBuffers& buffers, int lane);
    /// All lanes in parallel.
    void forces(ParticleState& particles, ForceBuffers& buffers);

    std::size_t candidate_pairs() const { return list_.pairs().size(); }
    int64_t builds() const { return list_.builds(); }

    /// Checkpoints: the Verlet list (pairs, pending pairs, reference positions, excluded
    /// pairs) and per pair ξ0 and the tangential spring. The coefficients are recomputed on
    /// restore: they are a pure function of the radii and the parameters.
    void save(checkpoint::ByteWriter& out) const;
    /// Throws CheckpointError when the saved list does not fit `particles`.
    void restore(checkpoint::ByteReader& in, const ParticleState& particles);

private:
    struct PairData {
        contact::PairCoefficients c;  ///< k_n == 0 marks "not yet computed"
        double xi0 = 0;               ///< initial overlap of a formerly bonded pair
        Vec3 spring;                  ///< tangential spring s (§4.3)
    };
    const BeamSet* beams_;
    ContactParams params_;
    double dt_;
    VerletList list_;
    std::vector<PairData> data_;
};

}  // namespace rockdem
