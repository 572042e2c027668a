#pragma once
// The Hertz–Mindlin contact stage of both phases (docs/model.md §4.1–§4.3, §4.5): pairs that are
// not held by an intact beam interact when they overlap. Candidates come from one Verlet list;
// per-pair data (coefficients, ξ0 of formerly bonded pairs, tangential spring) is kept parallel
// to the list and carried over rebuilds.
//
// One force path for both phases: a scalar distance test over the listed pairs sorts out those
// that do not touch, the touching ones go through the batched kernel W at a time, and their forces
// are added in pair order into a lane's force buffer (fixed chunks of the sorted pair list, so the
// sum depends on the lane count only). What differs between the phases is set once, in
// ContactStageOptions, or per step, in ContactScope:
//
// Loading (§6): never-bonded neighbours and pairs whose beam broke; bonded pairs (`beams`) are
// excluded and a breaking beam's pair is allowed into the list in the step it breaks.
//
// Deposition (§2.2): no beams, friction μ_dep, optional rolling resistance; one lane. The list is
// built over a window of the spheres (the awake ones and the sleepers they can reach); the scope
// skips pairs of two sleepers and marks the spheres in contact (the drag acts on them only).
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

/// What distinguishes the phases' contact stages, fixed at construction.
struct ContactStageOptions {
    double skin = 0.5;               ///< Verlet skin in R_min (§4.5: 0.5 in the loading)
    int lanes = 1;                   ///< force lanes the pairs are split into (ForceBuffers::lanes)
    /// Loading: bonded pairs (all intact at construction) are excluded, a broken beam's pair
    /// starts from its initial overlap ξ0 (§4.1). Null: no beams (deposition).
    const BeamSet* beams = nullptr;
    double rolling_friction = 0;     ///< μ_r ≥ 0 of the rolling resistance (deposition), 0 = none
    /// Loading: the normal damping limited to m_red/Δt (§4.2). The deposition keeps the plain
    /// law: it is stable at its Δt, and the limit would change every prepared packing.
    bool limit_damping = false;
};

/// The step's active set as the contact stage sees it. Empty spans: every particle is active
/// and nobody asks who touches (the loading).
struct ContactScope {
    std::span<const uint8_t> awake;  ///< per particle; pairs of two sleepers (0) are skipped
    std::span<uint8_t> touching;     ///< per particle; set to 1 for every sphere in a contact
};

class ContactStage {
public:
    /// The list starts empty: update_neighbors() or rebuild() fills it.
    ContactStage(const ContactParams& params, double dt, const ContactStageOptions& options);

    /// Neighbour stage: rebuilds the list when the skin is used up or pairs were allowed.
    void update_neighbors(const ParticleState& particles);
    /// The beam of (i, j) broke: the pair may touch from now on, with offset ξ0 (§4.1).
    void allow(int32_t i, int32_t j) { list_.allow(i, j); }
    /// Contact forces of the pairs of lane `lane` into its force buffer, for the active set
    /// `scope`. Lanes may run in parallel: a lane writes its own buffer and its own pairs' data.
    void forces_lane(ParticleState& particles, ForceBuffers& buffers, int lane, const ContactScope& scope = {});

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
    /// The coefficients of pair (i, j), its damping limited to what Δt resolves if asked (§4.2).
    contact::PairCoefficients pair_coefficients(const ParticleState& particles, int32_t i, int32_t j) const;
    /// After the list changed: carries the pair data, computes it for new pairs and refreshes
    /// the distance test, so that the force lanes always find it current.
    void refresh_pair_data(const ParticleState& particles);
    /// reach2_, spring_set_ and the lanes' hit buffers from the pair data.
    void refresh_distance_test();
    /// The batched kernel on the `lanes` ≤ W touching pairs `hits`: o[0..2] force on j, o[3..5]
    /// torque on i, o[6..8] torque on j, o[9..11] the new spring, o[12] the normal force.
    void batch_kernel(const ParticleState& particles, const int32_t* hits, std::size_t lanes,
                      double (&o)[13][simd::kWidth]) const;
    /// The batched kernel on `count` ≤ W touching pairs `hits`, their forces (and the rolling
    /// resistance) added in order into f, t; their members marked in `touching` if given.
    void add_batch(ParticleState& particles, Vec3* f, Vec3* t, std::span<uint8_t> touching, const int32_t* hits,
                   std::size_t count);

    const BeamSet* beams_;  ///< see ContactStageOptions::beams
    ContactParams params_;
    double dt_;
    bool damping_limited_;  ///< see ContactStageOptions::limit_damping
    int lanes_;
    double rolling_friction_;
    VerletList list_;
    std::vector<PairData> data_;
    /// Parallel to the pairs: (R_i + R_j − ξ0)², the distance test's bound, and whether the
    /// spring may be non-zero (clear: it is +0, nothing to erase).
    std::vector<double> reach2_;
    std::vector<uint8_t> spring_set_;
    /// Per lane, room for all of its pairs: the touching ones of this step. Written through a
    /// local count, so that the lanes never write a shared cache line (no vector end pointer).
    std::vector<std::vector<int32_t>> hits_;
};

}  // namespace rockdem
