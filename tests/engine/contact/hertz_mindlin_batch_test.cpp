// The batched sphere–sphere kernel (the deposition's contact stage) against the scalar kernel
// of hertz_mindlin.hpp, lane by lane, on random touching pairs: sticking and sliding contacts,
// fresh and loaded springs, springs out of the tangent plane (Luding rotation), damping below and
// above the cap. Tolerance 1e-9:
// the overlap is R_i + R_j − |d| with |d| ≈ 40 and ξ ≈ 1e-3, so one ulp of |d| (fused or not)
// moves it by ~1e-12 relative; a wrong term or factor is off by far more.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "contact/hertz_mindlin_batch.hpp"

using namespace rockdem;
using namespace rockdem::contact;

namespace {

double rel_diff(const Vec3& a, const Vec3& b, double scale) { return norm(a - b) / scale; }

}  // namespace

TEST_CASE("Batched Hertz-Mindlin kernel gives the scalar kernel's forces, torques and springs in every lane",
          "[engine][contact]") {
    using simd::Batch;
    using simd::kWidth;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
    const double dt = 1.05;
    int sliding = 0, sticking = 0, rotated = 0, pressed = 0, capped = 0;
    for (int round = 0; round < static_cast<int>(1600 / kWidth); ++round) {  // 1600 pairs at any width
        alignas(64) double lane[27][kWidth];
        std::vector<PairCoefficients> c(kWidth);
        std::vector<Vec3> xi(kWidth), xj(kWidth), vi(kWidth), vj(kWidth), wi(kWidth), wj(kWidth), s(kWidth);
        for (std::size_t l = 0; l < kWidth; ++l) {
            const double ri = 1 + 19 * pos(rng), rj = 1 + 19 * pos(rng);
            c[l] = sphere_pair_coefficients(1.0, 0.3, 25.0, 0.5, ri, rj);
            Vec3 dir{u(rng), u(rng), u(rng)};
            dir *= 1.0 / norm(dir);
            const double overlap = 1e-3 * std::min(ri, rj) * (0.01 + pos(rng));
            // Every other lane limits its damping to a random fraction of k_n √ξ A (§4.2).
            if (l % 2 == 1) c[l].damping_cap = 1.5 * pos(rng) * c[l].k_n * std::sqrt(overlap) * c[l].damping;
            xi[l] = Vec3{u(rng), u(rng), u(rng)} * 50.0;
            xj[l] = xi[l] + (ri + rj - overlap) * dir;
            vi[l] = Vec3{u(rng), u(rng), u(rng)} * 1e-5;
            vj[l] = Vec3{u(rng), u(rng), u(rng)} * 1e-5;
            wi[l] = Vec3{u(rng), u(rng), u(rng)} * 1e-4;
            wj[l] = Vec3{u(rng), u(rng), u(rng)} * 1e-4;
            // Fresh, small (sticking) and large (sliding) springs, some out of the tangent plane.
            const int kind = (round + static_cast<int>(l)) % 3;
            s[l] = kind == 0 ? Vec3{} : Vec3{u(rng), u(rng), u(rng)} * (kind == 1 ? 1e-7 : 1e-2);
            const Vec3 d = xj[l] - xi[l];
            lane[0][l] = c[l].k_n, lane[1][l] = c[l].damping, lane[2][l] = c[l].k_t, lane[3][l] = c[l].friction;
            lane[4][l] = c[l].r_i, lane[5][l] = c[l].r_j, lane[6][l] = c[l].r_i + c[l].r_j;
            lane[22][l] = c[l].damping_cap;
            const Vec3 dv = vj[l] - vi[l];
            for (int k = 0; k < 3; ++k) {
                lane[7 + k][l] = (&d.x)[k];
                lane[10 + k][l] = (&dv.x)[k];
                lane[13 + k][l] = (&wi[l].x)[k];
                lane[16 + k][l] = (&wj[l].x)[k];
                lane[19 + k][l] = (&s[l].x)[k];
            }
        }
        PairLanes in;
        Batch* fields[] = {&in.k_n, &in.damping, &in.k_t, &in.friction, &in.r_i, &in.r_j, &in.reach};
        for (int k = 0; k < 7; ++k) *fields[k] = Batch::load_aligned(lane[k]);
        in.damping_cap = Batch::load_aligned(lane[22]);
        for (int k = 0; k < 3; ++k) {
            in.d[k] = Batch::load_aligned(lane[7 + k]);
            in.dv[k] = Batch::load_aligned(lane[10 + k]);
            in.w_i[k] = Batch::load_aligned(lane[13 + k]);
            in.w_j[k] = Batch::load_aligned(lane[16 + k]);
            in.spring[k] = Batch::load_aligned(lane[19 + k]);
        }
        const ContactLanes out = sphere_sphere_contact_batch(in, dt);
        alignas(64) double o[13][kWidth];
        for (int k = 0; k < 3; ++k) {
            out.force_on_j[k].store_aligned(o[k]);
            out.torque_i[k].store_aligned(o[3 + k]);
            out.torque_j[k].store_aligned(o[6 + k]);
            out.spring[k].store_aligned(o[9 + k]);
        }
        out.normal_force.store_aligned(o[12]);
        for (std::size_t l = 0; l < kWidth; ++l) {
            Vec3 spring = s[l];
            ContactForce ref;
            REQUIRE(sphere_sphere_contact(c[l], xi[l], xj[l], vi[l], vj[l], wi[l], wj[l], dt, spring, ref));
            (ref.sliding ? sliding : sticking)++;
            if (ref.normal_force > 0) ++pressed;
            if (c[l].k_n * std::sqrt(ref.overlap) * c[l].damping > c[l].damping_cap) ++capped;
            if (norm2(s[l]) > 0 && std::abs(dot(s[l], ref.normal)) > 1e-3 * norm(s[l])) ++rotated;
            // Scales of the terms summed (the elastic and the viscous force cancel near release).
            const double f_scale = c[l].k_n * std::sqrt(ref.overlap) *
                                   (ref.overlap + c[l].damping * norm(vj[l] - vi[l]) + 1e-300);
            const double t_scale = f_scale * std::max(c[l].r_i, c[l].r_j);
            const double s_scale = std::max(norm(spring), norm(s[l])) + dt * 1e-3;
            INFO("lane " << l << " batch f_n " << o[12][l] << " scalar " << ref.normal_force << " scale " << f_scale);
            CHECK(std::abs(o[12][l] - ref.normal_force) <= 1e-9 * f_scale);
            CHECK(rel_diff(Vec3{o[0][l], o[1][l], o[2][l]}, ref.force_on_j, f_scale) <= 1e-9);
            CHECK(rel_diff(Vec3{o[3][l], o[4][l], o[5][l]}, ref.torque_i, t_scale) <= 1e-9);
            CHECK(rel_diff(Vec3{o[6][l], o[7][l], o[8][l]}, ref.torque_j, t_scale) <= 1e-9);
            CHECK(rel_diff(Vec3{o[9][l], o[10][l], o[11][l]}, spring, s_scale) <= 1e-9);
        }
    }
    // The draw covered both branches of the Coulomb limit and the rotation of stored springs.
    CHECK(sliding > 100);
    CHECK(sticking > 100);
    CHECK(rotated > 100);
    CHECK(pressed > 1000);
    CHECK(capped > 200);
}
