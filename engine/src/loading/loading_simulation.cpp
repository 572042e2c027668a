#include "loading/loading_simulation.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include <omp.h>
#include <time.h>

#include "dynamics/integrator.hpp"
#include "platform/stage_timer.hpp"
#include "rockdem/config_rules.hpp"

namespace rockdem {

namespace {
/// CPU time of the calling thread (a vDSO-free syscall, ~0.3 µs: called twice per lane and step).
double this_thread_cpu_seconds() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void require(bool ok, const std::string& field, double value, const std::string& range) {
    if (!ok) throw std::invalid_argument(field + " = " + std::to_string(value) + " is out of range (" + range + ")");
}

constexpr double kPi = 3.14159265358979323846;

/// D0 of the sample: the container diameter, or twice the largest lateral extent if unset.
double sample_diameter(const Sample& s) {
    if (s.diameter > 0) return s.diameter;
    double r = 0;
    for (std::size_t p = 0; p < s.size(); ++p)
        r = std::max(r, std::hypot(s.position[p].x, s.position[p].y) + s.radius[p]);
    return 2 * r;
}

ParticleState clamped_particles(const Sample& sample, const RunConfig& config, ClampLayers& clamps) {
    ParticleState p = make_particle_state(sample, config.sample.density);
    clamps = select_clamp_layers(p, config.loading.clamp_thickness);
    return p;
}
}  // namespace

TimeScale resolve_time_scale(const Sample& sample, const RunConfig& config, const CancelFlag* cancel) {
    const LoadingParams& l = config.loading;
    require_valid(config);
    if (sample.size() == 0 || sample.bonds.empty()) throw std::invalid_argument("sample has no particles or no beams");

    TimeScale t;
    t.mode = l.time_mode;
    // The §5.4 bound is computed for ρ = 1; it scales with √ρ.
    t.dt = l.dt_auto ? stable_time_step(sample, config.beams, config.contacts, l.dt_factor) * std::sqrt(config.sample.density) : l.dt;
    require(t.dt > 0 && std::isfinite(t.dt), l.dt_auto ? "loading.dt (auto)" : "loading.dt", t.dt, "> 0");
    const double c_affine = estimated_wave_speed(sample, config.beams, config.sample.density);
    double z_lo = 1e300, z_hi = -1e300;
    for (std::size_t p = 0; p < sample.size(); ++p) {
        z_lo = std::min(z_lo, sample.position[p].z - sample.radius[p]);
        z_hi = std::max(z_hi, sample.position[p].z + sample.radius[p]);
    }
    const double height = z_hi - z_lo;
    t.wave_speed_affine = c_affine;
    if (l.wave_speed == WaveSpeedSource::measured) t.wave = measure_wave_speed(sample, config, WavePulse{}, cancel);
    const double c_l = l.wave_speed == WaveSpeedSource::measured ? t.wave.c_l : c_affine;
    t.wave_speed = c_l;
    const double crossing_time = 0.5 * sample_diameter(sample) / c_l;  // T_r = (D0/2)/c_L
    t.crossing_steps = crossing_time / t.dt;
    t.strain_per_step = l.strain_rate_per_step;
    t.tc_steps = config.analysis.tc_auto ? 25.0 : config.analysis.tc;
    if (l.time_mode == TimeMode::physical) {
        // ε̇ = strain_per_tc / T_r (§6.5); t_c = T_r unless analysis.tc fixes it.
        t.strain_per_step = l.strain_per_tc * t.dt / crossing_time;
        if (config.analysis.tc_auto) t.tc_steps = t.crossing_steps;
    }
    t.q_h = t.strain_per_step / t.dt * height / c_l;
    // T_ramp = 2H_s/c_L. Literal mode keeps the affine bound here: the ramp only has to be slow
    // against a crossing, and literal runs keep the loading history they were calibrated with.
    const double c_ramp = l.time_mode == TimeMode::physical ? c_l : c_affine;
    t.ramp_steps = l.ramp_steps >= 0 ? l.ramp_steps : static_cast<int64_t>(std::ceil(2 * height / c_ramp / t.dt));
    if (l.driving == Driving::adiabatic) {
        // ⌈quiet_tc · t_c⌉, without letting a product like 2.2 · 25 = 55.000000000000007 round up.
        const double wait = l.quiet_tc * t.tc_steps;
        t.hold_steps = static_cast<int64_t>(std::ceil(wait - 1e-9 * wait));
    }
    return t;
}

LoadingSetup resolve_setup(const Sample& sample, const RunConfig& config, const CancelFlag* cancel) {
    return resolve_setup(sample, config, resolve_time_scale(sample, config, cancel));
}

LoadingSetup resolve_setup(const Sample&, const RunConfig& config, const TimeScale& t) {
    LoadingSetup s;
    s.time_scale = t;
    s.lanes = config.threads > 0 ? config.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    s.curve_interval = config.loading.curve_interval;
    s.expected_end_strain = config.loading.max_strain;
    return s;
}

LoadingSimulation::LoadingSimulation(const Sample& sample, const RunConfig& config, const LoadingSetup& setup)
    : setup_(setup),
      sample_id_(morton_order(sample, 8.0)),  // cell ≈ one mean particle diameter
      sample_(reordered(sample, sample_id_)),
      clamps_(),
      // The same particles twice (a pure function of the sample): the beams are made from them
      // before the world that holds them, whose contact stage excludes the beams' pairs.
      beams_(sample_, clamped_particles(sample_, config, clamps_), config.beams),
      world_(clamped_particles(sample_, config, clamps_), config.contacts, setup.time_scale.dt,
             ContactStageOptions{.skin = 0.5, .lanes = setup.lanes, .beams = &beams_, .limit_damping = true}),
      lane_out_(setup.lanes),
      lane_times_(setup.lanes),
      lane_cpu_(setup.lanes, 0.0) {
    platen_.strain_per_step = setup.time_scale.strain_per_step;
    platen_.ramp_steps = setup.time_scale.ramp_steps;
    platen_.height = clamps_.height();
    beam_settings_.rule.eps_th = config.beams.eps_th;
    beam_settings_.rule.theta_th = config.beams.theta_th_deg * kPi / 180.0;
    beam_settings_.rule.tension_only = config.beams.tension_only;
    beam_settings_.rule.theta_includes_twist = config.beams.theta_includes_twist;
    beam_settings_.beta = config.beams.damping;
    beam_settings_.breaking = setup.breaking;
    beam_settings_.path = setup.beam_kernel;
    const double d0 = sample_diameter(sample);
    area_ = kPi * d0 * d0 / 4;
    world_.contacts.update_neighbors(world_.particles);
    for (auto& o : lane_out_) o.breaks.reserve(256);
    step_breaks_.reserve(1024);
    removed_slots_.reserve(1024);
}

struct LoadingSimulation::Stages {
    LoadingSimulation& sim;
    EventSink& sink;
    bool curve_step;
    void first_half() { sim.integrate_first_half(); }
    void kinematics() { sim.apply_clamp_kinematics(); }
    void neighbors() { sim.update_neighbors(); }
    void forces_and_second_half() { sim.forces_and_second_half(curve_step); }
    void boundary() { sim.measure_boundary(); }
    void events(StageTimer& timer) { sim.emit_events(sink, curve_step, timer); }
};

void LoadingSimulation::step(EventSink& sink) {
    ++step_;
    Stages stages{*this, sink, step_ % setup_.curve_interval == 0};
    step_world(world_, stages);
}

void LoadingSimulation::integrate_first_half() {
    // F and T are cleared here, where each block's are last read, and the other lanes' buffers
    // where they are reduced: each thread clears what it already holds in its cache, and the
    // force stage finds every lane at zero.
    half_kick_and_drift(world_.particles, setup_.time_scale.dt, ActiveSet::all(setup_.lanes), Orientations::track,
                        /*clear_forces=*/true);
}

void LoadingSimulation::apply_clamp_kinematics() {
    if (top_override_) {
        impose_clamps(world_.particles, clamps_, top_displacement_, top_speed_);
        top_override_ = false;
    } else {
        // Adiabatic driving holds the platen until hold_steps have passed without a break.
        const bool moving = step_ > hold_until_;
        if (moving) ++drive_step_;
        impose_clamps(world_.particles, clamps_, platen_.displacement(drive_step_),
                      moving ? platen_.speed(drive_step_, setup_.time_scale.dt) : 0.0);
    }
}

void LoadingSimulation::update_neighbors() {
    if (setup_.contacts) world_.contacts.update_neighbors(world_.particles);
}

void LoadingSimulation::forces_and_second_half(bool want_energy) {
    beam_settings_.want_energy = want_energy;
    const int lanes = setup_.lanes;
    const std::size_t n = world_.particles.size();
    // A particle crossing a tenth of the sample in one step is already a blow-up; catching it
    // here keeps absurd (finite) coordinates away from the neighbour grid.
    const double max_step = 0.1 * clamps_.height();
    int64_t bad = static_cast<int64_t>(n);
    // One region for stages 4 and 5 with one barrier between them: every lane's buffer must be
    // complete before any particle range is reduced. Lanes are dealt round-robin to the threads
    // the runtime actually gives, so fewer threads than lanes still computes every lane (and the
    // same sums: the lane partition, not the thread count, fixes the order of additions).
#pragma omp parallel num_threads(lanes) reduction(min : bad)
    {
        const int threads = omp_get_num_threads(), tid = omp_get_thread_num();
        const double cpu0 = this_thread_cpu_seconds();
        for (int lane = tid; lane < lanes; lane += threads) {
            beam_forces_lane(lane);
            contact_forces_lane(lane);
        }
#pragma omp barrier
        {
            // Thread 0's reduction and second half-kick is the figure (it holds lane 0).
            double other_thread = 0;
            StageTimer timer(tid == 0 ? world_.times.integrate : other_thread);
            for (int lane = tid; lane < lanes; lane += threads) {
                const LaneRange r = lane_range(n, lanes, lane);
                const int64_t b = reduce_and_second_half_kick(world_.particles, world_.buffers, setup_.time_scale.dt,
                                                              r.begin, r.end, max_step);
                if (b >= 0) bad = std::min(bad, b);
            }
        }
        lane_cpu_[tid] += this_thread_cpu_seconds() - cpu0;
    }
    world_.times.beams = lane_times_[0].beams;
    world_.times.contacts = lane_times_[0].contacts;
    if (bad < static_cast<int64_t>(n))
        throw NonFiniteError(step_, sample_id_[bad],
                             "non-finite or runaway state at loading step " + std::to_string(step_) + ", particle " +
                                 std::to_string(sample_id_[bad]) + " (Δt = " + std::to_string(setup_.time_scale.dt) +
                                 " τ0 too large?)");
}

void LoadingSimulation::beam_forces_lane(int lane) {
    StageTimer timer(lane_times_[lane].beams);
    rockdem::beam_forces_lane(beams_, world_.particles, world_.buffers, lane, beam_settings_, lane_out_[lane]);
}

void LoadingSimulation::contact_forces_lane(int lane) {
    if (!setup_.contacts) return;
    StageTimer timer(lane_times_[lane].contacts);
    world_.contacts.forces_lane(world_.particles, world_.buffers, lane);
}

void LoadingSimulation::measure_boundary() {
    // Forces exerted by the free particles on each clamp layer (clamp–clamp beams are not
    // evaluated and intra-layer contacts cancel), σ compression-positive (§6.3).
    double f_top = 0, f_bottom = 0;
    for (const int32_t q : clamps_.top) f_top += world_.particles.f[q].z;
    for (const int32_t q : clamps_.bottom) f_bottom += world_.particles.f[q].z;
    stress_top_ = f_top / area_;
    stress_bottom_ = -f_bottom / area_;
}

void LoadingSimulation::emit_events(EventSink& sink, bool curve_step, StageTimer& timer) {
    // The sink's calls are counted apart, in sink, and left out of the events stage's `timer`.
    step_breaks_.clear();
    removed_slots_.clear();
    double energy = 0;
    for (auto& o : lane_out_) {
        energy += o.energy;
        for (auto& b : o.breaks) {
            removed_slots_.push_back(b.slot);
            step_breaks_.push_back(b.event);
        }
    }
    if (!step_breaks_.empty()) {
        const double eps = strain();
        std::sort(step_breaks_.begin(), step_breaks_.end(),
                  [](const BreakEvent& a, const BreakEvent& b) { return a.beam_id < b.beam_id; });
        for (auto& e : step_breaks_) {
            e.step = step_;
            e.strain = eps;
            if (setup_.contacts) world_.contacts.allow(e.i, e.j);
            e.i = sample_id_[e.i];
            e.j = sample_id_[e.j];
            if (e.i > e.j) std::swap(e.i, e.j);
        }
        beams_.remove(removed_slots_);
        // A break in step s holds the platen in steps s+1 … s+H−1 (H ≥ t_c): every break of its
        // burst (gap < t_c) comes while the platen stands; it moves again in step s+H.
        if (setup_.time_scale.hold_steps > 0) hold_until_ = step_ + setup_.time_scale.hold_steps - 1;
        if (first_break_step_ < 0) {
            first_break_step_ = step_;
            first_break_strain_ = eps;
        }
        StageTimer in_sink(world_.times.sink, timer);
        sink.on_breaks(step_breaks_);
    }
    if (curve_step) {
        CurvePoint c;
        c.step = step_;
        c.strain = strain();
        c.stress = stress();
        c.stress_top = stress_top_;
        c.stress_bottom = stress_bottom_;
        c.broken = beams_.broken_count();
        c.kinetic_energy = kinetic_energy(world_.particles);
        c.beam_energy = energy;
        StageTimer in_sink(world_.times.sink, timer);
        sink.on_curve(c);
    }
    if (step_ % setup_.progress_interval == 0) {
        Progress pr;
        pr.phase = Phase::loading;
        pr.step = step_;
        pr.strain = strain();
        // 1 is reported once, by the caller, when the run has really ended.
        last_fraction_ = std::max(last_fraction_, std::min(0.99, strain() / setup_.expected_end_strain));
        pr.fraction = last_fraction_;
        StageTimer in_sink(world_.times.sink, timer);
        sink.on_progress(pr);
    }
}

double LoadingSimulation::beam_energy() const {
    const ParticleState& p = world_.particles;
    double e = 0;
    for (const BeamRecord& r : beams_.active()) {
        const BeamDeformation d = beam_deformation(p.x[r.i], p.x[r.j], rotation_matrix(p.q[r.i]),
                                                   rotation_matrix(p.q[r.j]), r.frame, r.L0);
        e += rockdem::beam_energy(r.k, d, r.L0).total();
    }
    return e;
}

void LoadingSimulation::save(checkpoint::ByteWriter& out) const {
    out.value("step", step_);
    out.value("platen.drive_step", drive_step_);
    out.value("platen.hold_until", hold_until_);
    out.array("particles.x", world_.particles.x);
    out.array("particles.v", world_.particles.v);
    out.array("particles.w", world_.particles.w);
    out.array("particles.f", world_.particles.f);
    out.array("particles.t", world_.particles.t);
    out.array("particles.q", world_.particles.q);
    out.array("beams.active", beams_.active_bonds());
    world_.contacts.save(out);
    out.value("stress_top", stress_top_);
    out.value("stress_bottom", stress_bottom_);
    out.value("first_break_step", first_break_step_);
    out.value("first_break_strain", first_break_strain_);
    out.value("progress.fraction", last_fraction_);
    out.value("progress.expected_end_strain", setup_.expected_end_strain);
}

void LoadingSimulation::restore(checkpoint::ByteReader& in) {
    const std::size_t n = world_.particles.size();
    const auto step = in.value<int64_t>("step");
    const auto drive_step = in.value<int64_t>("platen.drive_step");
    const auto hold_until = in.value<int64_t>("platen.hold_until");
    auto x = in.array<Vec3>("particles.x", n);
    auto v = in.array<Vec3>("particles.v", n);
    auto w = in.array<Vec3>("particles.w", n);
    auto f = in.array<Vec3>("particles.f", n);
    auto t = in.array<Vec3>("particles.t", n);
    auto q = in.array<Quat>("particles.q", n);
    const auto active = in.array<int32_t>("beams.active");
    if (step < 0) throw CheckpointError("checkpoint's step " + std::to_string(step) + " is negative");
    if (drive_step < 0 || drive_step > step)
        throw CheckpointError("checkpoint's platen step " + std::to_string(drive_step) + " is outside 0.." +
                              std::to_string(step));
    try {
        beams_.restore_active(active);
    } catch (const std::invalid_argument& e) {
        throw CheckpointError(std::string("checkpoint's beams do not fit the sample: ") + e.what());
    }
    world_.contacts.restore(in, world_.particles);
    stress_top_ = in.value<double>("stress_top");
    stress_bottom_ = in.value<double>("stress_bottom");
    first_break_step_ = in.value<int64_t>("first_break_step");
    first_break_strain_ = in.value<double>("first_break_strain");
    last_fraction_ = in.value<double>("progress.fraction");
    setup_.expected_end_strain = in.value<double>("progress.expected_end_strain");
    world_.particles.x.swap(x);
    world_.particles.v.swap(v);
    world_.particles.w.swap(w);
    world_.particles.f.swap(f);
    world_.particles.t.swap(t);
    world_.particles.q.swap(q);
    step_ = step;
    drive_step_ = drive_step;
    hold_until_ = hold_until;
}

uint64_t LoadingSimulation::state_hash() const {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, std::size_t bytes) {
        const auto* c = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < bytes; ++k) {
            h ^= c[k];
            h *= 1099511628211ull;
        }
    };
    mix(world_.particles.x.data(), world_.particles.x.size() * sizeof(Vec3));
    mix(world_.particles.v.data(), world_.particles.v.size() * sizeof(Vec3));
    mix(world_.particles.w.data(), world_.particles.w.size() * sizeof(Vec3));
    mix(world_.particles.q.data(), world_.particles.q.size() * sizeof(Quat));
    std::vector<int32_t> ids;
    for (const BeamRecord& r : beams_.active()) ids.push_back(r.bond);
    std::sort(ids.begin(), ids.end());
    mix(ids.data(), ids.size() * sizeof(int32_t));
    return h;
}

}  // namespace rockdem
