#pragma once
// The Hertz–Mindlin contact stage of both phases (docs/model.md §4.1–§4.3, §4.5): pairs that are
// not held by an intact beam interact when they overlap. Candidates come from one Verlet list;
// per-pair data (coefficients, ξ0 of formerly bonded pairs, tangential spring) is kept parallel
// to the list and carried over rebuilds.
//
// Loading (§6): never-bonded neighbours and pairs whose beam broke; bonded pairs are excluded
// and a breaking beam's pair is allowed into the list in the step it breaks. Forces go into the
// lanes' force buffers: fixed chunks of the sorted pair list, so the sum depends on the thread
// count only.
//
// Deposition (§2.2): no beams, friction μ_dep; the list is built over a window of the spheres
// (the awake ones and the sleepers they can reach) and pairs of two sleepers are skipped.
// `deposition_forces` adds the same forces into the particle arrays, marks the spheres in
// contact (the drag acts on them only) and adds the optional rolling resistance.
#include <cstdint>
#include <span>
#include <vector>

#include "beam/beam_set.hpp"
#include "checkpoint/checkpoint_file.hpp"
#include "contact/hertz_mindlin.hpp"
#include "dynamics/force_buffers.hpp"
#include "dynamics/particle_state.hpp"
#include "dynamics/simd.hpp"
#include "neighbor/verlet_list.hpp"
#include "rockdem/params.hpp"

namespace rockdem {

class ContactStage {
public:
    /// Loading: skin 0.5 R_min (§4.5). Bonded pairs of `beams` (all intact at construction) are excluded.
    ContactStage(const ParticleState& particles, const BeamSet& beams, const ContactParams& params,
                 double dt, double skin = 0.5);
    /// Deposition: no beams; the list starts empty (rebuild() fills it).
    ContactStage(const ContactParams& params, double dt, double skin);

    /// Neighbour stage: rebuilds the list when the skin is used up or pairs were allowed.
    void update_neighbors(const ParticleState& particles);
    /// The beam of (i, j) broke: the pair may touch from now on, with offset ξ0 (§4.1).
    void allow(int32_t i, int32_t j) { list_.allow(i, j); }
    /// Contact forces of lane `lane` into its force buffer.
    void forces_lane(ParticleState& particles, ForceBuffers& buffers, int lane);
    /// All lanes in parallel.
    void forces(ParticleState& particles, ForceBuffers& buffers);

    /// Deposition neighbour stage (VerletList window form): true when the two largest
    /// displacements (of `movers` and retired spheres) sum to more than the skin, or the list
    /// was invalidated (particles inserted).
    bool needs_rebuild(const ParticleState& particles, std::span<const int32_t> movers) const {
        return list_.needs_rebuild(particles.x, movers);
    }
    /// Sphere i falls asleep (leaves the movers): its displacement keeps counting until the next rebuild.
    void retire(const ParticleState& particles, int32_t i) { list_.retire(particles.x, i); }
    void rebuild(const ParticleState& particles, std::span<const int32_t> window, std::span<const uint8_t> awake);
    void invalidate() { list_.invalidate(); }
    /// Deposition forces into particles.f/t (one thread); touching[p] = 1 for every sphere in a
    /// contact. Pairs of two sleepers (awake == 0) are skipped. `rolling_friction` μ_r ≥ 0.
    void deposition_forces(ParticleState& particles, std::span<const uint8_t> awake, std::span<uint8_t> touching,
                           double rolling_friction);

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
    /// The coefficients of pair (i, j), its damping limited to what Δt resolves (§4.2).
    contact::PairCoefficients pair_coefficients(const ParticleState& particles, int32_t i, int32_t j) const;
    /// After the list changed: carries the pair data and computes it for new pairs.
    void refresh_pair_data(const ParticleState& particles);
    /// The batched kernel on the `lanes` ≤ W touching pairs `hits`: o[0..2] force on j, o[3..5]
    /// torque on i, o[6..8] torque on j, o[9..11] the new spring, o[12] the normal force.
    void batch_kernel(const ParticleState& particles, const int32_t* hits, std::size_t lanes,
                      double (&o)[13][simd::kWidth]) const;
    /// After the pair data changed: reach2_ and spring_set_ from them.
    void refresh_distance_test();
    /// Deposition: appends to hits_ the pairs of [begin, end) that touch (a member awake) and
    /// erases the springs of those that do not.
    void collect_touching(const ParticleState& particles, std::span<const uint8_t> awake, std::size_t begin,
                          std::size_t end);
    /// Deposition: the batched kernel for the `lanes` ≤ W touching pairs `hits`, their forces
    /// added in order.
    void touching_batch(ParticleState& particles, std::span<uint8_t> touching, const int32_t* hits,
                        std::size_t lanes, double rolling_friction);

    const BeamSet* beams_;  ///< null during deposition
    ContactParams params_;
    double dt_;
    /// Loading: the damping cap of §4.2. The deposition keeps the plain law: it is stable at its
    /// Δt, and the cap would change every prepared packing.
    bool damping_limited_;
    VerletList list_;
    std::vector<PairData> data_;
    std::vector<int32_t> hits_;  ///< deposition: listed pairs that touch this step (reused)
    /// Parallel to the pairs (both phases): (R_i + R_j − ξ0)², the distance test's bound, and
    /// whether the spring may be non-zero (clear: it is +0, nothing to erase).
    std::vector<double> reach2_;
    std::vector<uint8_t> spring_set_;
    bool distance_test_stale_ = true;  ///< pair data changed since refresh_distance_test
};

}  // namespace rockdem
