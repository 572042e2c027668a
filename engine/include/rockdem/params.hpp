#pragma once
// Plain parameter structs with the defaults of docs/model.md §10/§13. The engine never
// parses JSON: service/config maps a run configuration onto these and validates it once.
// Units: lengths in R_min, density in ρ, moduli in E_b, time in τ0 (docs/model.md §0).
#include <cstdint>
#include <string>

namespace rockdem {

/// Deposition (docs/model.md §2.2).
struct DepositionParams {
    double friction = 0.5;          ///< μ_dep, Coulomb friction in deposition contacts
    double rolling_friction = 0.0;  ///< μ_r, rolling resistance during deposition (0 = none)
    double gravity = 1e-6;          ///< g_dep in E_b/(ρ R_min)
    double drag = 1e-3;             ///< γ_g global viscous drag in 1/τ0
    /// Particles inserted per batch at the paper cross-section (N = 20000); a sample of scale s
    /// (§2.5) inserts s² of it, so a batch is always the same number of layers. §2.2 says
    /// 300–500 (one layer); 1000 (≈ 2.5 layers) with surface insertion (docs/preparation.md).
    int batch = 1000;
    std::string method = "dynamic"; ///< "dynamic" (particles fall and collide) or "geometric"
};

/// The specimen (docs/model.md §1, §2).
struct SampleParams {
    int particles = 20000;          ///< target N; container scales with (N/20000)^(1/3) (§2.5)
    double radius_ratio = 20;       ///< R_max/R_min
    double radius_mode = 5;         ///< R̄, mode of the paper's p(R)
    double radius_sigma = 0.68;     ///< σ_R (docs/model.md §2.2: Φ ≈ 0.40–0.42 measured ⇒ 0.68 for N ≈ 20000; docs/preparation.md)
    double density = 1;             ///< ρ
    DepositionParams deposition;
    std::string file;               ///< particles `id x y z r` to load instead of preparing
    std::string beams_file;         ///< beams `i j` to load with `file`

    static constexpr double kPaperDiameter = 438.57;  ///< D0 at N = 20000 [S]
    static constexpr double kPaperHeight = 1008.71;   ///< H0 at N = 20000 [S]
    /// s = (N/20000)^(1/3) (§2.5).
    double scale() const;
    double diameter() const { return kPaperDiameter * scale(); }
    double height() const { return kPaperHeight * scale(); }
};

enum class BeamNetwork { contact, delaunay, regular };
enum class BeamTheory { euler_bernoulli, timoshenko };

/// Beams (docs/model.md §2.3, §3).
struct BeamParams {
    BeamNetwork network = BeamNetwork::contact;
    /// g_tol / min(R_i, R_j). §2.3 allows tuning it for ⟨n_c⟩ ≈ 5.8: the N = 20000 default
    /// packing gives ⟨n_c⟩ = 4.41 at 1e-3, 5.46 at 0.16, 5.75 at 0.22, 5.84 at 0.24 (docs/preparation.md).
    double gap_tolerance = 0.23;
    double radius_factor = 1;       ///< λ: r_b = λ min(R_i, R_j)
    double youngs_modulus = 1;      ///< E_b
    double poisson = 0.3;           ///< ν_b
    BeamTheory theory = BeamTheory::euler_bernoulli;
    double eps_th = 0.003;          ///< ε_th
    double theta_th_deg = 2.0;      ///< Θ_th in degrees (converted to radians once)
    bool tension_only = false;      ///< ε_eff = max(ε, 0)
    bool theta_includes_twist = false;
    double damping = 0.1;           ///< β in τ0 (§3.6)
};

/// Hertz–Mindlin contacts between unbonded particles (docs/model.md §4).
struct ContactParams {
    /// E_p in E_b. Calibrated (docs/calibration.md, docs/model.md §11 item 5): grains
    /// stiffer than the cement, so a pair whose beam broke in compression keeps carrying its
    /// load through the Hertz contact; with E_p = E_b the solid was ductile.
    double youngs_modulus = 20;
    double poisson = 0.3;           ///< ν_p
    double damping = 10;            ///< A in τ0 (Brilliantov viscoelastic constant)
    double friction = 0.5;          ///< μ
};

enum class TimeMode { literal, physical };
/// Where the P-wave speed c_L of the time scales (§6.5) comes from: the pulse measurement on
/// the bonded sample, or the affine upper bound (no measurement, cheaper, too fast).
enum class WaveSpeedSource { measured, affine };
/// How the platen is driven (docs/model.md §6.2): at its constant rate, or adiabatically — held
/// still from each break until the sample has been quiet for `quiet_tc` t_c (≥ 1), so the platen
/// never moves while a burst runs (the limit of infinitely slow driving, §6.5).
enum class Driving { constant, adiabatic };

/// Strain-controlled uniaxial compression (docs/model.md §5, §6).
struct LoadingParams {
    double dt = 0.1;                    ///< Δt in τ0
    bool dt_auto = false;               ///< pick the largest safe Δt (§5.4)
    /// "auto" Δt as this fraction of the stiffness bound min √(m/K) (§5.4); docs/performance.md
    /// measures the catalogue at this value against half of it.
    double dt_factor = 0.6;
    double strain_rate_per_step = 1.8e-7;  ///< ε̇Δt
    double clamp_thickness = 15;        ///< h_cl in R_min
    int64_t ramp_steps = -1;            ///< platen ramp; -1 = measured 2H_s/c_L, 0 = none
    /// Stop when σ < this · σ_c for 1000 steps after the peak (§6.4). Calibrated: the rubble
    /// squeezed between the platens keeps 1–5 % of σ_c after the drop, so 0.01 was never met.
    double stop_stress_fraction = 0.05;
    double max_strain = 0.05;           ///< safety cap
    TimeMode time_mode = TimeMode::literal;
    /// Physical mode: strain per crossing time T_r = (D0/2)/c_L, so ε̇ = strain_per_tc / T_r
    /// (the paper's 25 × 1.8e-7, §6.5).
    double strain_per_tc = 4.5e-6;
    WaveSpeedSource wave_speed = WaveSpeedSource::measured;
    int curve_interval = 20;            ///< steps between curve points
    Driving driving = Driving::constant;
    /// Adiabatic driving: quiet time after a break before the platen moves again, in units of the
    /// run's t_c, in [1, 100]. 1 = exactly when the burst is known to have ended; more also waits
    /// through the next quiet t_c's (breaks there are new bursts at the same strain).
    double quiet_tc = 1;
};

struct AnalysisParams {
    double tc = 25;                 ///< correlation time in steps (§7.2)
    /// t_c is the run's own: the crossing time of D0/2 in steps in physical mode, the paper's
    /// 25 steps in literal mode (`tc` is then ignored).
    bool tc_auto = false;
};

/// When a loading run writes a checkpoint of its complete state (docs/model.md §6.6). Either
/// trigger fires at the next step boundary; checkpoints do not change the trajectory (the
/// whole state, the neighbour list included, is saved, nothing is rebuilt), so these fields
/// are not part of the configuration a checkpoint is checked against.
struct CheckpointParams {
    /// Every K loading steps; 0 = no step trigger (JSON null).
    int64_t every_steps = 0;
    /// Every T seconds of wall time; 0 = no time trigger. 300 s costs well under 1 % at N = 20000
    /// (docs/performance.md) and bounds the work a crash loses to five minutes.
    double every_seconds = 300;
};

/// Everything one run needs. `threads` = 0 means all hardware threads.
struct RunConfig {
    uint64_t seed = 1;
    int threads = 0;
    SampleParams sample;
    BeamParams beams;
    ContactParams contacts;
    LoadingParams loading;
    AnalysisParams analysis;
    CheckpointParams checkpoint;
};

}  // namespace rockdem
