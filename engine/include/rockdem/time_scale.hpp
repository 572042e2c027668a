#pragma once
// How a run keeps time (docs/model.md §6.5): one record, resolved once per run by
// resolve_time_scale, held by the loading's setup and its result, written into every checkpoint
// and recorded by the store (runs.time_mode … hold_steps, schema/README.md).
#include <cstddef>
#include <cstdint>

#include "rockdem/params.hpp"

namespace rockdem {

/// The measured P-wave speed of a bonded, unloaded sample (docs/model.md §6.5, pulse method).
struct WaveSpeed {
    double c_l = 0;             ///< path / arrival_time, R_min/τ0
    double arrival_time = 0;    ///< t_arrival = bottom_time − top_time, τ0
    double arrival_steps = 0;   ///< t_arrival / dt
    double height = 0;          ///< H_s = z_top − z_bottom of the sample
    double path = 0;            ///< distance between the two clamp interfaces the wave crosses
    double dt = 0;              ///< Δt of the measurement (the §5.4 bound), τ0
    int64_t steps_run = 0;      ///< steps simulated (until the first peak at the bottom had passed)
    double pulse_duration = 0;  ///< the pulse actually used, τ0
    double top_time = 0;        ///< from pulse start to 10 % of the first peak of σ_top, τ0
    double bottom_time = 0;     ///< from pulse start to 10 % of the first peak of σ_bottom, τ0
    double top_peak = 0, bottom_peak = 0;  ///< those first peaks, E_b
    double wall_seconds = 0;
};

/// The run's time scale: literal mode drives at the configured ε̇Δt and cuts bursts at
/// analysis.tc; physical mode derives both from the sample's P-wave speed c_L (t_c = the
/// crossing time of D0/2).
struct TimeScale {
    TimeMode mode = TimeMode::literal;
    double dt = 0.1;                 ///< Δt in τ0
    double strain_per_step = 0;      ///< ε̇Δt at full speed
    double tc_steps = 25;            ///< the run's t_c in steps
    int64_t ramp_steps = 0;          ///< platen velocity ramp (§6.2)
    double wave_speed = 0;           ///< c_L used: measured unless loading.wave_speed = affine, R_min/τ0
    double wave_speed_affine = 0;    ///< the affine upper bound of c_L
    double crossing_steps = 0;       ///< (D0/2)/(c_L Δt)
    double q_h = 0;                  ///< ε̇ H_s / c_L: strain loaded while a wave crosses the height
    WaveSpeed wave;                  ///< the measurement (c_l = 0 when not measured)
    /// Adiabatic driving: steps the platen waits after a break, ⌈quiet_tc · t_c⌉; 0 = constant driving.
    int64_t hold_steps = 0;

    /// Adiabatic driving is exactly a positive hold (quiet_tc ≥ 1 and t_c > 0 make it ≥ 1 step).
    Driving driving() const { return hold_steps > 0 ? Driving::adiabatic : Driving::constant; }
};

// A checkpoint's "time_scale" section is this struct's bytes (run_loading.cpp): a change of its
// layout makes every earlier checkpoint unreadable, so it needs a new checkpoint format.
static_assert(sizeof(WaveSpeed) == 104 && sizeof(TimeScale) == 184, "the checkpoint layout of TimeScale changed");
static_assert(offsetof(TimeScale, dt) == 8 && offsetof(TimeScale, wave) == 72 && offsetof(TimeScale, hold_steps) == 176,
              "the checkpoint layout of TimeScale changed");

}  // namespace rockdem
