#include "sample/deposition.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

#include "dynamics/integrator.hpp"

namespace rockdem {

namespace {

void require(bool ok, const std::string& field, double value, const char* range) {
    if (!ok) throw std::invalid_argument(field + " = " + std::to_string(value) + " is out of range (" + range + ")");
}

constexpr double kHertzTimeFactor = 2.9432;  // t_c = k ξ_max / v, k = 4/5·B(2/5, 1/2)

}  // namespace

ContactParams deposition_contact_params(const SampleParams& sample) {
    // Deposition contacts use the §4 material with the deposition friction μ_dep and the
    // dissipative constant calibrated as §4.2 asks: A = 25 τ0 gives e ≈ 0.5 for a head-on
    // collision of two R̄ = 5 spheres at 1e-3 R_min/τ0 (tests/engine/contact; A = 10 gives 0.73,
    // and the piles then take several times longer to come to rest).
    // The grain stiffness is pinned at E_p = E_b = 1 here, not taken from the loading's
    // calibrated contacts.youngs_modulus (docs/calibration.md): the deposition only needs a
    // packing with small overlaps (§2.2: ≈ 0.6 % strain at the bottom), A = 25 was calibrated for
    // this stiffness, and a 20× stiffer contact would cut Δt_dep by 20^(2/5) ≈ 3.3 for the same
    // geometry. The packing is bonded stress-free (§2.3), so its overlaps do not enter the solid.
    ContactParams contacts;
    contacts.youngs_modulus = 1.0;
    contacts.friction = sample.deposition.friction;
    contacts.damping = 25.0;
    return contacts;
}

Deposition::Deposition(const SampleParams& sample, const ContactParams& contacts, uint64_t seed,
                       DepositionControls controls)
    : sample_(sample), contacts_(contacts), ctl_(controls), radii_(sample), rng_(seed) {
    // Sphere–sphere and wall contacts both use the deposition friction μ_dep (§2.2).
    contacts_.friction = sample.deposition.friction;
    const DepositionParams& d = sample.deposition;
    // prepare_sample checked the configuration (config_rules.hpp); these hold by construction.
    assert(sample.particles >= 20 && sample.density > 0 && d.gravity > 0 && d.batch >= 1);
    assert(contacts.youngs_modulus > 0 && contacts.poisson > -1 && contacts.poisson < 0.5 && contacts.damping >= 0);
    (void)d;

    wall_radius_ = 0.5 * sample.diameter();
    height_ = sample.height();
    r_max_ = radii_.r_max();
    require(wall_radius_ > r_max_, "sample.particles", sample.particles,
            "container radius must exceed the largest particle radius");

    if (ctl_.dt > 0) {
        dt_ = ctl_.dt;
    } else {
        // The fastest dynamics: the smallest sphere (R = 1) hitting a rigid wall at the largest
        // impact speed: falling from the top of the insertion slab onto the pile (5 R_max), or
        // after a surface drop, from at most 2 R_max (a stack of dropped spheres landing, or a
        // sphere rolling off a big one). Resolve that Hertz contact time with 12 steps (the
        // typical collision is slower and bigger; Verlet is stable to ~3 steps per contact).
        const double m = 4.0 / 3.0 * M_PI * sample.density;
        const double k = contact::wall_coefficients(contacts.youngs_modulus, contacts.poisson, 0, 0, 1.0).k_n;
        const double fall = ctl_.insertion == DepositionControls::Insertion::slab ? 5.0 * r_max_
                                                                                : std::max(2.0 * r_max_, ctl_.drop_max);
        const double v = std::sqrt(2.0 * d.gravity * fall);
        const double xi_max = std::pow(5.0 * m * v * v / (4.0 * k), 0.4);
        dt_ = kHertzTimeFactor * xi_max / v / 12.0;
    }
    require(dt_ > 0 && std::isfinite(dt_), "deposition dt", dt_, "> 0");
    world_.emplace(
        ParticleState{}, contacts_, dt_,
        ContactStageOptions{.skin = ctl_.skin, .rolling_friction = sample.deposition.rolling_friction});
}

double Deposition::pile_top() const {
    if (spheres().x.empty()) return 0.0;
    std::vector<double> top(spheres().size());
    for (std::size_t i = 0; i < spheres().size(); ++i) top[i] = spheres().x[i].z + spheres().radius[i];
    const std::size_t k = static_cast<std::size_t>(0.95 * double(top.size() - 1));
    std::nth_element(top.begin(), top.begin() + k, top.end());
    return top[k];
}

void Deposition::insert_batch() {
    z_top_ = pile_top();
    // The batch knob counts spheres per batch at the paper's cross-section; a smaller container
    // gets the same number of layers per batch (s² of it, §2.5), not a taller stack.
    const double area_ratio = sample_.scale() * sample_.scale();
    const auto batch = static_cast<std::size_t>(std::max(1.0, std::ceil(sample_.deposition.batch * area_ratio)));
    // Spheres deferred by the last surface insertion (its layer was full) come first.
    std::vector<double> radii(std::move(deferred_));
    deferred_.clear();
    while (radii.size() < batch) radii.push_back(radii_.draw(rng_));
    // Largest first: random sequential insertion jams late for big spheres, not for small ones.
    std::sort(radii.begin(), radii.end(), std::greater<>());
    batch_begin_ = spheres().size();
    if (ctl_.insertion == DepositionControls::Insertion::surface)
        insert_on_surface(radii);
    else
        insert_in_slab(radii);
    // New spheres start with zero force: gravity enters at the first force evaluation.
    world_->contacts.invalidate();
}

void Deposition::insert_on_surface(const std::vector<double>& radii) {
    // Columns of edge 2 R_max: a sphere can only meet spheres of its own and the 8 neighbouring
    // columns when it falls straight down (R + R_j ≤ 2 R_max).
    const double cell = 2.0 * r_max_;
    const int nc = static_cast<int>(std::ceil(2.0 * wall_radius_ / cell)) + 1;
    auto column = [&](double c) { return std::clamp(static_cast<int>((c + wall_radius_) / cell), 0, nc - 1); };
    std::vector<std::vector<int32_t>> pile(static_cast<std::size_t>(nc) * nc), fresh(pile.size());
    auto add = [&](std::vector<std::vector<int32_t>>& cols, std::size_t i) {
        cols[column(spheres().x[i].x) * nc + column(spheres().x[i].y)].push_back(static_cast<int32_t>(i));
    };
    for (std::size_t i = 0; i < spheres().size(); ++i) add(pile, i);
    // Highest top first, so that hit_height stops at the first sphere too low to matter.
    auto top = [&](int32_t j) { return spheres().x[j].z + spheres().radius[j]; };
    for (auto& col : pile) std::sort(col.begin(), col.end(), [&](int32_t a, int32_t b) { return top(a) > top(b); });
    // Height at which a sphere of radius r at (x, y) first touches a sphere of `cols` falling
    // straight down (the floor: z = r).
    auto hit_height = [&](const std::vector<std::vector<int32_t>>& cols, const Vec3& p, double r) {
        double z_hit = r;
        auto scan = [&](const std::vector<int32_t>& col) {
            for (int32_t j : col) {
                // z_j + √h2 ≤ z_j + R_j + r: this and every lower top stay below z_hit (the
                // margin covers the rounding of the two sums).
                if (top(j) + r < z_hit - 1e-9) break;
                const double dx = spheres().x[j].x - p.x, dy = spheres().x[j].y - p.y, s = r + spheres().radius[j];
                const double h2 = s * s - dx * dx - dy * dy;
                if (h2 > 0) z_hit = std::max(z_hit, spheres().x[j].z + std::sqrt(h2));
            }
        };
        // The sphere's own column first: it nearly always holds the sphere it lands on, and the
        // height found there lets the neighbouring columns stop after their top layer instead of
        // being scanned to the floor. A maximum does not depend on the order of the columns.
        const int cx = column(p.x), cy = column(p.y);
        scan(cols[cx * nc + cy]);
        for (int a = std::max(cx - 1, 0); a <= std::min(cx + 1, nc - 1); ++a)
            for (int b = std::max(cy - 1, 0); b <= std::min(cy + 1, nc - 1); ++b)
                if (a != cx || b != cy) scan(cols[a * nc + b]);
        return z_hit;
    };
    auto overlaps_fresh = [&](const Vec3& p, double r) {
        const int cx = column(p.x), cy = column(p.y);
        for (int a = std::max(cx - 1, 0); a <= std::min(cx + 1, nc - 1); ++a)
            for (int b = std::max(cy - 1, 0); b <= std::min(cy + 1, nc - 1); ++b)
                for (int32_t j : fresh[a * nc + b]) {
                    const double s = r + spheres().radius[j];
                    if (norm2(spheres().x[j] - p) < s * s) return true;
                }
        return false;
    };
    for (double r : radii) {
        const double reach = wall_radius_ - r;
        Vec3 p;
        for (int attempt = 0;; ++attempt) {
            do {
                p.x = rng_.uniform(-reach, reach);
                p.y = rng_.uniform(-reach, reach);
            } while (p.x * p.x + p.y * p.y > reach * reach);
            // Above everything of the pile in its column (so it overlaps none of it), a drop
            // height δ up. Spheres of this batch are avoided by rejection (they fall with it).
            const double delta = rng_.uniform(ctl_.drop_min, ctl_.drop_max);
            p.z = hit_height(pile, p, r) + delta;
            if (!overlaps_fresh(p, r)) break;
            if (attempt >= 200) break;
        }
        if (overlaps_fresh(p, r)) {
            // The layer is full: this and the remaining (smaller) spheres wait for the next
            // batch instead of stacking into towers that would still be falling when the pile
            // top is measured (a small container holds only tens of spheres per layer).
            deferred_.push_back(r);
            continue;
        }
        append_sphere(p, r);
        add(fresh, spheres().size() - 1);
    }
}

void Deposition::insert_in_slab(const std::vector<double>& radii) {
    double z_lo = z_top_ + r_max_, z_hi = z_top_ + 3.0 * r_max_;
    // Spheres already reaching into the slab (a few tall ones of the pile) must be avoided too.
    std::vector<std::size_t> obstacles;
    for (std::size_t i = 0; i < spheres().size(); ++i)
        if (spheres().x[i].z + spheres().radius[i] > z_lo) obstacles.push_back(i);
    const std::size_t first_new = spheres().size();
    for (double r : radii) {
        Vec3 p;
        for (int attempt = 0;; ++attempt) {
            if (attempt > 0 && attempt % 2000 == 0) z_hi += r_max_;  // slab too full: make it taller
            const double reach = wall_radius_ - r;
            p.x = rng_.uniform(-reach, reach);
            p.y = rng_.uniform(-reach, reach);
            if (p.x * p.x + p.y * p.y > reach * reach) continue;
            p.z = (z_hi - z_lo > 2 * r) ? rng_.uniform(z_lo + r, z_hi - r) : 0.5 * (z_lo + z_hi);
            bool free = true;
            for (std::size_t j = first_new; j < spheres().size() && free; ++j) {
                const double s = r + spheres().radius[j];
                free = norm2(spheres().x[j] - p) >= s * s;
            }
            for (std::size_t k = 0; k < obstacles.size() && free; ++k) {
                const std::size_t j = obstacles[k];
                const double s = r + spheres().radius[j];
                free = norm2(spheres().x[j] - p) >= s * s;
            }
            if (free) break;
        }
        append_sphere(p, r);
    }
}

void Deposition::append_sphere(const Vec3& p, double r) {
    const int32_t id = append_particle(spheres(), p, r, sample_.density);
    awake_.push_back(1);
    slow_steps_.push_back(0);
    touching_.push_back(0);
    landed_.push_back(0);
    floor_spring_.push_back({});
    wall_spring_.push_back({});
    wall_coefficients_.push_back(contact::wall_coefficients(contacts_.youngs_modulus, contacts_.poisson,
                                                            contacts_.damping, sample_.deposition.friction, r));
    active_.push_back(id);
}

int32_t Deposition::place_sphere(const Vec3& x, double radius) {
    append_sphere(x, radius);
    world_->contacts.invalidate();
    return static_cast<int32_t>(spheres().size() - 1);
}

void Deposition::integrate_first_half() {
    half_kick_and_drift(spheres(), dt_, ActiveSet::listed(active_), Orientations::ignore);
}

void Deposition::update_neighbors() {
    if (world_->contacts.needs_rebuild(spheres(), active_)) rebuild_neighbors();
}

void Deposition::rebuild_neighbors() {
    const ParticleState& p = spheres();
    const std::size_t n = p.size();
    // The active window: awake spheres and the sleepers they can reach before the next rebuild.
    // Two spheres within R_i + R_j + skin ≤ 2 R_max + skin of each other lie in the same or
    // neighbouring cells of that edge, so the sleepers of the cells next to an awake sphere's
    // are all that can pair with it. (A band below the lowest awake sphere would do too, but one
    // rattler near the floor then puts the whole pile into every rebuild.)
    const double cell = 2.0 * r_max_ + ctl_.skin;
    double z_max = 0;
    for (std::size_t i = 0; i < n; ++i) z_max = std::max(z_max, p.x[i].z);
    const int nxy = static_cast<int>(std::ceil(2.0 * wall_radius_ / cell)) + 1;
    const int nz = static_cast<int>(std::ceil(z_max / cell)) + 1;
    // Clamping is monotone and 1-Lipschitz in cells: spheres outside the box (pressed into a
    // wall) still land next to their neighbours.
    auto coord = [&](double c, double lo, int count) {
        return std::clamp(static_cast<int>(std::floor((c - lo) / cell)), 0, count - 1);
    };
    auto cell_of = [&](const Vec3& x) {
        return (std::size_t(coord(x.z, 0.0, nz)) * nxy + coord(x.y, -wall_radius_, nxy)) * nxy +
               coord(x.x, -wall_radius_, nxy);
    };
    near_awake_.assign(std::size_t(nxy) * nxy * nz, 0);
    for (const int32_t i : active_) {
        const int cx = coord(p.x[i].x, -wall_radius_, nxy), cy = coord(p.x[i].y, -wall_radius_, nxy),
                  cz = coord(p.x[i].z, 0.0, nz);
        for (int c = std::max(cz - 1, 0); c <= std::min(cz + 1, nz - 1); ++c)
            for (int b = std::max(cy - 1, 0); b <= std::min(cy + 1, nxy - 1); ++b)
                for (int a = std::max(cx - 1, 0); a <= std::min(cx + 1, nxy - 1); ++a)
                    near_awake_[(std::size_t(c) * nxy + b) * nxy + a] = 1;
    }
    window_.clear();
    for (std::size_t i = 0; i < n; ++i)
        if (awake_[i] || near_awake_[cell_of(p.x[i])]) window_.push_back(static_cast<int32_t>(i));
    world_->contacts.rebuild(p, window_, awake_);
}

void Deposition::clear_forces() {
    const double g = gravity_on_ ? sample_.deposition.gravity : 0.0;
    ParticleState& p = spheres();
    for (const int32_t i : active_) {
        p.f[i] = Vec3{0, 0, -p.mass[i] * g};
        p.t[i] = Vec3{};
        touching_[i] = 0;
    }
}

void Deposition::wall_forces() {
    const double mu_r = sample_.deposition.rolling_friction;
    ParticleState& p = spheres();
    for (const int32_t i : active_) {
        const double r = p.radius[i];
        const Vec3& x = p.x[i];
        const double xi_floor = r - x.z;
        const double rho2 = x.x * x.x + x.y * x.y, reach = wall_radius_ - r;
        if (xi_floor <= 0 && rho2 <= reach * reach) {  // touches neither (most spheres): no sqrt
            floor_spring_[i] = Vec3{};
            wall_spring_[i] = Vec3{};
            continue;
        }
        const double rho = std::sqrt(rho2);
        const double xi_wall = rho + r - wall_radius_;
        const contact::PairCoefficients& wc = wall_coefficients_[i];
        auto apply = [&](double xi, const Vec3& normal, Vec3& spring) {
            contact::ContactForce cf;
            if (!contact::sphere_wall_contact(wc, xi, normal, p.v[i], p.w[i], dt_, spring, cf)) return;
            touching_[i] = 1;
            p.f[i] += cf.force_on_j;
            p.t[i] += cf.torque_i;
            if (mu_r > 0) {
                const double w_reg = std::max(mu_r * r * cf.normal_force * dt_ * p.inv_inertia[i], 1e-300);
                p.t[i] += contact::rolling_resistance_torque(mu_r, r, cf.normal_force, p.w[i], w_reg);
            }
        };
        apply(xi_floor, Vec3{0, 0, -1}, floor_spring_[i]);
        if (rho > 0) apply(xi_wall, Vec3{x.x / rho, x.y / rho, 0}, wall_spring_[i]);
    }
}

void Deposition::contact_forces() {
    world_->contacts.forces_lane(spheres(), world_->buffers, 0, ContactScope{awake_, touching_});
}

void Deposition::add_drag() {
    // The drag γ_g acts on spheres in contact only: free fall stays ballistic. A global drag
    // would cap the fall speed at g/γ_g = 1e-3 and stretch a 40 R_min fall from 9e3 to 4e4 τ0,
    // while the paper's grains lose their energy in collisions (§2.1).
    const double drag = sample_.deposition.drag;
    ParticleState& p = spheres();
    for (const int32_t i : active_) {
        if (!touching_[i]) continue;
        p.f[i] -= (drag * p.mass[i]) * p.v[i];
        p.t[i] -= (drag * p.inertia[i]) * p.w[i];
        landed_[i] = 1;
    }
}

void Deposition::integrate_second_half() {
    // A sphere crossing R_max in one step has blown up (the fastest impact moves ~1e-2 R_min).
    const int64_t bad = second_half_kick(spheres(), dt_, ActiveSet::listed(active_), r_max_);
    if (bad >= 0)
        throw std::runtime_error("deposition: non-finite or runaway state at step " + std::to_string(steps_) +
                                 ", sphere " + std::to_string(bad) + " (dt " + std::to_string(dt_) + " tau0)");
}

void Deposition::update_sleep() {
    if (!sleeping_enabled_) return;
    const double depth = z_top_ - ctl_.sleep_depth_in_rmax * r_max_;
    const double v2 = ctl_.sleep_speed * ctl_.sleep_speed;
    ParticleState& p = spheres();
    bool changed = false;
    for (int32_t i : active_) {
        if (p.x[i].z < depth && norm2(p.v[i]) < v2) {
            if (++slow_steps_[i] >= ctl_.sleep_steps) {
                world_->contacts.retire(p, i);
                awake_[i] = 0;
                p.v[i] = Vec3{};
                p.w[i] = Vec3{};
                changed = true;
            }
        } else {
            slow_steps_[i] = 0;
        }
    }
    if (changed)
        active_.erase(std::remove_if(active_.begin(), active_.end(), [&](int32_t i) { return !awake_[i]; }),
                      active_.end());
}

struct Deposition::Stages {
    Deposition& dep;
    void first_half() { dep.integrate_first_half(); }
    void kinematics() {}
    void neighbors() { dep.update_neighbors(); }
    void forces_and_second_half() {
        StageTimes& t = dep.world_->times;
        {
            StageTimer timer(t.boundary, &t.serial);
            dep.clear_forces();  // gravity
            dep.wall_forces();
        }
        {
            StageTimer timer(t.contacts, &t.serial);
            dep.contact_forces();
        }
        {
            StageTimer timer(t.boundary, &t.serial);
            dep.add_drag();
        }
        StageTimer timer(t.integrate, &t.serial);
        dep.integrate_second_half();
    }
    void boundary() {}
    void events(StageTimer&) { dep.update_sleep(); }
};

void Deposition::step() {
    Stages stages{*this};
    step_world(*world_, stages);
    stats_.active_steps += double(active_.size());
    stats_.pair_steps += double(world_->contacts.candidate_pairs());
    ++steps_;
}

double Deposition::max_speed(std::size_t from) const {
    double v2 = 0;
    for (std::size_t i = from; i < spheres().size(); ++i) v2 = std::max(v2, norm2(spheres().v[i]));
    return std::sqrt(v2);
}

double Deposition::quantile_speed(std::size_t from, double q) const {
    if (from >= spheres().size()) return 0.0;
    std::vector<double> v2(spheres().size() - from);
    for (std::size_t i = from; i < spheres().size(); ++i) v2[i - from] = norm2(spheres().v[i]);
    const std::size_t k = static_cast<std::size_t>(q * double(v2.size() - 1));
    std::nth_element(v2.begin(), v2.begin() + k, v2.end());
    return std::sqrt(v2[k]);
}

double Deposition::max_contact_speed() const {
    // Spheres touching something; a fine in free fall through a pore is not "unrelaxed packing".
    double v2 = 0;
    // touching_ is fresh for the awake spheres; sleepers are at rest.
    for (const int32_t i : active_)
        if (touching_[i]) v2 = std::max(v2, norm2(spheres().v[i]));
    return std::sqrt(v2);
}

double Deposition::kinetic_energy() const { return rockdem::kinetic_energy(spheres()); }

void Deposition::check_cancel(const CancelFlag* cancel) const {
    if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
}

Packing Deposition::run(const std::function<void(int64_t, double)>& progress, const CancelFlag* cancel) {
    const double g = sample_.deposition.gravity;
    const int64_t max_batch_steps =
        ctl_.max_batch_steps > 0 ? ctl_.max_batch_steps
        : ctl_.insertion == DepositionControls::Insertion::slab
            ? static_cast<int64_t>(std::ceil(3.0 * std::sqrt(4.0 * r_max_ / g) / dt_))
            : static_cast<int64_t>(std::ceil(2.0 * std::sqrt(2.0 * ctl_.drop_max / g) / dt_));
    auto report = [&](double fraction) {
        if (progress) progress(steps_, std::clamp(fraction, 0.0, 1.0));
    };

    // Sedimentation, batch by batch, until the pile surface reaches H.
    const std::clock_t cpu0 = std::clock();
    for (;;) {
        check_cancel(cancel);
        const double top = pile_top();
        report(0.9 * top / height_);
        if (top >= height_) break;
        insert_batch();
        ++stats_.batches;
        // The batch has certainly landed once it had the time to fall through the slab (or
        // its drop height).
        const double drop = ctl_.insertion == DepositionControls::Insertion::slab ? 3.0 * r_max_ : ctl_.drop_max;
        const int64_t min_steps = static_cast<int64_t>(std::ceil(std::sqrt(2.0 * drop / g) / dt_));
        // Never end a batch while some of it is still in the air: in a small container a batch
        // stacks several layers high and its top would otherwise count as pile surface. The
        // hard limit is a fall through the whole container, thrice.
        const int64_t hard_steps =
            std::max(max_batch_steps, static_cast<int64_t>(std::ceil(3.0 * std::sqrt(2.0 * height_ / g) / dt_)));
        for (int64_t s = 1; s <= hard_steps; ++s) {
            step();
            if (s % 256 == 0) {
                check_cancel(cancel);
                const bool airborne = std::any_of(landed_.begin() + batch_begin_, landed_.end(), [](uint8_t l) { return !l; });
                if (s >= min_steps && !airborne &&
                    (s >= max_batch_steps || quantile_speed(batch_begin_, 0.9) < ctl_.batch_rest_speed))
                    break;
            }
        }
    }

    stats_.batch_steps = steps_;
    stats_.batch_active_steps = stats_.active_steps;
    const std::clock_t cpu1 = std::clock();
    stats_.batch_cpu = double(cpu1 - cpu0) / CLOCKS_PER_SEC;

    // Relaxation until the §2.2 item-7 criterion holds (or the cap).
    if (ctl_.relax_wakes_sleepers) {
        // §2.2 item 7 literally: everybody awake.
        sleeping_enabled_ = false;
        active_.clear();
        for (std::size_t i = 0; i < spheres().size(); ++i) {
            // A sleeper's force arrays were not cleared while it slept.
            if (!awake_[i]) spheres().f[i] = spheres().t[i] = Vec3{};
            awake_[i] = 1;
            active_.push_back(static_cast<int32_t>(i));
        }
        world_->contacts.invalidate();
    }
    double weight_scale = 0;
    for (std::size_t i = 0; i < spheres().size(); ++i) weight_scale += spheres().mass[i] * g * spheres().radius[i];
    Packing out;
    for (int64_t s = 1;; ++s) {
        step();
        if (s % 100 == 0) {
            check_cancel(cancel);
            out.kinetic_energy = kinetic_energy();
            out.max_speed = max_contact_speed();
            out.relaxed = out.kinetic_energy < ctl_.relax_energy * weight_scale && out.max_speed < ctl_.relax_speed;
            if (out.relaxed || s >= ctl_.max_relax_steps) break;
            if (s % 2000 == 0) report(0.9 + 0.1 * std::min(1.0, double(s) / double(ctl_.max_relax_steps)));
        }
    }
    report(1.0);
    stats_.relax_steps = steps_ - stats_.batch_steps;
    stats_.relax_cpu = double(std::clock() - cpu1) / CLOCKS_PER_SEC;

    // Trim at H.
    out.inserted = static_cast<int64_t>(spheres().size());
    for (std::size_t i = 0; i < spheres().size(); ++i)
        if (spheres().x[i].z + spheres().radius[i] <= height_) {
            out.position.push_back(spheres().x[i]);
            out.radius.push_back(spheres().radius[i]);
        }
    out.steps = steps_;
    out.stats = stats_;
    return out;
}

}  // namespace rockdem
