#pragma once
// Dynamic sedimentation (docs/model.md §2.2): batches of spheres fall under gravity into a
// cylinder, collide through the Hertz–Mindlin contact stage shared with loading
// (contact/contact_stage.hpp) with friction μ_dep, touch the floor and the cylindrical wall, and
// settle; buried settled spheres sleep.
//
// It steps the loading's World (world/world.hpp: the particles, the contact stage and the force
// lanes, and the named stages of a step) with the velocity-Verlet integrator of
// dynamics/integrator.hpp over the awake spheres (orientations not tracked because bonding
// resets them to identity). Deposition plugs in only gravity, the walls, insertion, drag and
// sleeping.
//
// Drag γ_g acts on spheres in contact only (see add_drag()). Batches are inserted just above the
// local pile surface by default (DepositionControls::insertion), not in the §2.2 slab.
//
// Stages of one step (the world's, world/world.hpp):
//   half-kick + drift (awake spheres) → neighbours → gravity → walls → contacts → drag →
//   half-kick (+ finiteness check) → sleep
// One thread: the contact forces are added in pair order straight into the particle arrays,
// so the result is deterministic per seed and independent of the thread count.
//
// Only the "active window" enters the neighbour search: every awake sphere plus the sleepers in
// the cells (edge 2 R_max + skin) next to an awake sphere's. Other sleepers cannot be reached
// before the next rebuild, and pairs of two sleepers are never searched (both are frozen: a
// sleeper scans only the awake members of the grid cells around it, HierarchicalGrid::
// find_moving). The list is rebuilt when the two largest displacements since the build (of awake
// spheres, or of spheres that fell asleep since) sum to more than the skin.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "dynamics/particle_state.hpp"
#include "rockdem/events.hpp"
#include "rockdem/params.hpp"
#include "rockdem/prepare.hpp"
#include "rockdem/vec3.hpp"
#include "sample/radius_distribution.hpp"
#include "sample/random.hpp"
#include "world/world.hpp"

namespace rockdem {

/// Tunables of the deposition that are not in the run configuration (docs/model.md §2.2 values).
struct DepositionControls {
    double dt = 0;                      ///< Δt_dep in τ0; 0 = derive from the softest-collision estimate
    /// Where a batch is inserted. surface (default): each sphere at a random (x, y), a drop
    /// height δ ∈ [drop_min, drop_max] above the highest sphere (or the floor) it would meet
    /// falling straight down. slab: §2.2 item 3 literally, [z_top + R_max, z_top + 3 R_max].
    /// Why not the slab: a 20–60 R_min fall takes ~1e4 τ0 per batch at g_dep = 1e-6, ~2/3 of
    /// all sedimentation steps, and the spheres then hit the pile 3–10× faster than they
    /// would after a short drop (denser packing, more overlap). docs/preparation.md.
    enum class Insertion { surface, slab };
    Insertion insertion = Insertion::surface;
    double drop_min = 0.5;              ///< δ range in R_min (surface insertion)
    double drop_max = 5.0;
    /// Verlet skin in R_min. Large: spheres fall far between rebuilds, and most listed pairs
    /// touch anyway. It changes only the cost, never the result (the touching pairs and their
    /// order are the same): at N = 20000 3.0 took 6 % less CPU than 1.5 (half the rebuilds,
    /// 26 % more listed pairs); 0.6 and 1.0 were slower at N = 2000.
    double skin = 3.0;
    /// Next batch when 90 % of the last batch move slower than this. Not max|v| < 1e-4 (§2.2
    /// item 5): with 1:20 radii single fines keep trickling down pores and along the wall, and
    /// the slow tail of the settling (q90 from 1e-3 to 1e-4) costs as many steps as the fall.
    /// The next batch and the final relaxation finish the settling.
    double batch_rest_speed = 1e-3;
    /// A buried sphere slower than this ... (§2.2 says 1e-6. Buried spheres keep jittering while
    /// batches land above them and fines sift down the pores; at 1e-5 the active set still
    /// grew to most of the pile (28 CPU minutes at N = 20000). 1e-4 for 1000 steps means it
    /// moved less than 0.1 R_min in 1000 τ0.)
    double sleep_speed = 1e-4;
    int64_t sleep_steps = 1000;         ///< ... for this many steps falls asleep
    double sleep_depth_in_rmax = 3;     ///< buried = centre deeper than this · R_max below z_top
    double relax_energy = 1e-8;         ///< E_kin < relax_energy · Σ m g R ...
    double relax_speed = 1e-6;          ///< ... and max|v| of touching spheres below this: relaxed
    /// Give up relaxing after this many steps (reported as Packing::relaxed = false): fines
    /// trickling through pores and along the wall keep E_kin above the §2.2 criterion for long.
    int64_t max_relax_steps = 20000;
    /// 0 = 3·sqrt(4 R_max / g)/Δt (§2.2 item 5) for slab insertion, 2·sqrt(2 δ_max / g)/Δt
    /// (twice the longest drop) for surface insertion: the next batch then lands on a pile
    /// that is still settling, i.e. a continuous rain (docs/preparation.md).
    int64_t max_batch_steps = 0;
    /// true: §2.2 item 7 literally, the final relaxation wakes the sleepers. false (default):
    /// sleepers stay frozen. Woken, they take up at once the overburden that accumulated on
    /// them while they slept and start a compaction wave: at N = 20000 E_kin rose to
    /// 0.025 Σ m g R within 5000 steps instead of decaying (README).
    bool relax_wakes_sleepers = false;
};

/// Where the steps of a deposition went (for the benchmark and the README profile).
struct DepositionStats {
    int64_t batches = 0;
    int64_t batch_steps = 0;      ///< steps while batches fall and settle
    int64_t relax_steps = 0;      ///< steps of the final relaxation
    double active_steps = 0;      ///< Σ over steps of integrated (awake) spheres
    double batch_active_steps = 0;  ///< the same sum up to the end of the batches
    double active_steps_before_relax() const { return batch_active_steps; }
    double pair_steps = 0;        ///< Σ over steps of listed pairs
    double batch_cpu = 0, relax_cpu = 0;  ///< process CPU seconds per phase
};

/// Result of a deposition: the settled, trimmed packing (no beams yet).
struct Packing {
    std::vector<Vec3> position;
    std::vector<double> radius;
    int64_t steps = 0;
    bool relaxed = false;       ///< the §2.2 item-7 criterion was met
    double max_speed = 0;       ///< max |v| of touching spheres at the end of relaxation
    double kinetic_energy = 0;  ///< at the end of relaxation
    int64_t inserted = 0;       ///< spheres inserted before trimming
    DepositionStats stats;
};

/// The contact material of the deposition (E_p = E_b, A = 25 τ0, friction μ_dep; why in the .cpp).
ContactParams deposition_contact_params(const SampleParams& sample);

class Deposition {
public:
    /// Validates the parameters (std::invalid_argument naming the field).
    Deposition(const SampleParams& sample, const ContactParams& contacts, uint64_t seed,
               DepositionControls controls = {});

    /// Runs to the end; `progress(step, fraction)` every few hundred steps. Throws Cancelled.
    Packing run(const std::function<void(int64_t, double)>& progress, const CancelFlag* cancel);

    double dt() const { return dt_; }
    /// Inserts the next batch without stepping (run() calls it; public for tests).
    void insert_batch();
    const std::vector<Vec3>& positions() const { return spheres().x; }
    const std::vector<double>& radii() const { return spheres().radius; }
    /// The spheres as the integrator sees them (for tests of the shared stages).
    ParticleState& particles() { return spheres(); }
    int64_t neighbor_builds() const { return world_->contacts.builds(); }
    /// Wall time per stage so far (gravity, walls and drag under boundary, sleeping under events).
    const StageTimes& stage_times() const { return world_->times; }
    /// Advances one step of the §2.2 dynamics without inserting (run() calls it; public for tests).
    void step();
    /// Places one awake sphere at rest at `x` (tests of the shared stages); returns its id.
    int32_t place_sphere(const Vec3& x, double radius);
    /// Gravity on (default) or off (for closed-form tests of the contact path).
    void set_gravity(bool on) { gravity_on_ = on; }

private:
    void insert_on_surface(const std::vector<double>& radii);  ///< surface insertion (see controls)
    void insert_in_slab(const std::vector<double>& radii);     ///< §2.2 item 3
    void append_sphere(const Vec3& p, double r);
    double pile_top() const;  ///< 95th percentile of z + R, 0 for an empty container
    struct Stages;  ///< the deposition's parts in the world's stages
    ParticleState& spheres() { return world_->particles; }
    const ParticleState& spheres() const { return world_->particles; }
    void integrate_first_half();
    void update_neighbors();
    void rebuild_neighbors();
    void clear_forces();   ///< gravity on the awake spheres
    void wall_forces();
    void contact_forces();
    void add_drag();
    void integrate_second_half();
    void update_sleep();
    double max_speed(std::size_t from) const;
    double quantile_speed(std::size_t from, double q) const;  ///< q-quantile of |v|, spheres from..end
    double max_contact_speed() const;          ///< over spheres touching a sphere or a wall
    double kinetic_energy() const;
    void check_cancel(const CancelFlag* cancel) const;

    SampleParams sample_;
    ContactParams contacts_;
    DepositionControls ctl_;
    RadiusDistribution radii_;
    Random rng_;
    double dt_ = 0, wall_radius_ = 0, height_ = 0, r_max_ = 0, z_top_ = 0;

    // The particles (dense ids in insertion order), the contact stage over the active window
    // (ascending global ids) and one force lane, which writes straight into the particle arrays.
    std::optional<World> world_;  ///< made once Δt_dep is known; held inline, no pointer to follow
    std::vector<uint8_t> awake_;
    std::vector<int32_t> active_;  ///< ids of awake spheres, ascending
    std::vector<int32_t> slow_steps_;
    std::vector<uint8_t> touching_;  ///< touched a sphere or a wall this step (drag applies)
    std::vector<uint8_t> landed_;    ///< has touched a sphere or a wall since insertion
    std::vector<Vec3> floor_spring_, wall_spring_;
    std::vector<contact::PairCoefficients> wall_coefficients_;  ///< per sphere, floor and cylinder alike
    std::size_t batch_begin_ = 0;  ///< first id of the current batch
    std::vector<double> deferred_;  ///< radii that found no room in the last surface layer
    bool sleeping_enabled_ = true;
    bool gravity_on_ = true;

    std::vector<int32_t> window_;
    std::vector<uint8_t> near_awake_;  ///< per cell of edge 2 R_max + skin: next to an awake sphere
    int64_t steps_ = 0;
    DepositionStats stats_;
};

/// prepare_sample with deposition tunables other than the defaults (bench_prepare's knobs).
Sample prepare_sample(const SampleParams& sample, const BeamParams& beams, uint64_t seed,
                      const DepositionControls& controls, const ProgressFn& progress = {},
                      const CancelFlag* cancel = nullptr);

}  // namespace rockdem
