// The sphere–sphere law has one definition (contact_law.hpp, namespace law)
// in two forms: the branch-free one the pair kernel's block of lanes runs
// (pair_lanes.hpp, called as the kernel calls it, lanes::compute_block) and
// the branching one of the Eigen pieces the walls and surfaces use
// (sphere_sphere_kinematics, sphere_sphere_stiffness, evaluate_contact,
// contact_elastic_energy). Over many random contact states — radii 5–25 mm,
// moduli 50 MPa–5 GPa, overlaps 1e-5–1e-2 of the radii, relative velocities
// 1e-4–1 m/s and spins 1e-2–100 rad/s, shear forces and rolling moments from
// none to twice their limits (so that some slide and some stick), random
// pair properties with rolling and twisting on and off, YADE's and the
// paper's lever forms — both must give the same force, torques, updated
// history and energies: a select that picks the wrong side, or a form that
// drifts from the other, shows here.
//
// Tolerance: the two do the same operations in the same order (the lanes'
// selects pick what the branches compute), but the kernel is built
// for the processor's x86-64 level, where a fused multiply-add rounds once
// where the scalar code rounds twice; some 250 operations per contact give
// at most a few thousand ulp: 1e-11 of each quantity's scale (measured on
// the 4 000 contacts of each variant: all within 1e-12, 3 beyond 1e-13;
// a formula that differs moves them by 1e-3 or more). States within
// 1e-9 of a Coulomb or rolling limit are not drawn (there one rounding can
// flip the branch, and both answers are right).
#include "pair_lanes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace fdcosim::dem {
namespace {

struct Draw {
  std::mt19937_64 random{20261223};
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(random); }
  bool coin(double p = 0.5) { return uniform(0.0, 1.0) < p; }
  Vec3 vector(double scale) { return Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)) * scale; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = vector(1.0);
      if (v.norm() > 0.1 && v.norm() < 1.0) return v.normalized();
    }
  }
};

// One contact: what both paths are given.
struct State {
  PairProperties pair;
  double young1, young2, r1, r2, dt;
  Vec3 branch, dv, w1, w2;
  ContactHistory history;
};

State draw_state(Draw& d, bool rolling, bool twisting) {
  State s;
  s.pair.stiffness_ratio = d.uniform(0.2, 1.0);
  s.pair.friction_angle = d.uniform(0.1, 1.2);
  s.pair.rolling = rolling;
  s.pair.rolling_stiffness = d.uniform(0.05, 2.0);
  s.pair.rolling_limit = d.coin(0.2) ? -1.0 : d.uniform(0.05, 1.5);
  s.pair.rolling_stiffness_form = d.coin() ? RollingStiffness::yade : RollingStiffness::paper_eq8;
  s.pair.rolling_limit_form = d.coin() ? RollingLimit::yade : RollingLimit::paper_eq7;
  s.pair.twisting = twisting;
  s.pair.twisting_stiffness = d.uniform(0.5, 3.0);
  s.pair.twisting_limit = d.coin(0.2) ? -1.0 : d.uniform(0.05, 1.5);
  s.young1 = std::pow(10.0, d.uniform(7.7, 9.7));
  s.young2 = d.coin() ? s.young1 : std::pow(10.0, d.uniform(7.7, 9.7));
  s.r1 = d.uniform(0.005, 0.025);
  s.r2 = d.uniform(0.005, 0.025);
  s.dt = 0.0;  // the block's, set by the caller
  const Vec3 n = d.unit();
  const double overlap = std::pow(10.0, d.uniform(-5.0, -2.0)) * std::min(s.r1, s.r2);
  s.branch = (s.r1 + s.r2 - overlap) * n;
  s.dv = d.vector(std::pow(10.0, d.uniform(-4.0, 0.0)));
  s.w1 = d.vector(std::pow(10.0, d.uniform(-2.0, 2.0)));
  s.w2 = d.vector(std::pow(10.0, d.uniform(-2.0, 2.0)));
  // Histories in the contact plane, of sizes around their limits.
  const double kn = series_stiffness(particle_normal_stiffness(s.young1, s.r1), particle_normal_stiffness(s.young2, s.r2));
  const double fn = kn * overlap;
  const Vec3 t = (d.unit() - n * n.dot(d.unit())).normalized();
  s.history.shear_force = d.coin(0.1) ? Vec3::Zero() : Vec3(t * (d.uniform(0.0, 2.0) * fn * std::tan(s.pair.friction_angle)));
  const Vec3 b = (d.unit() - n * n.dot(d.unit())).normalized();
  const double lever = std::min(s.r1, s.r2);
  s.history.rolling_moment = rolling ? Vec3(b * (d.uniform(0.0, 2.0) * fn * lever)) : Vec3::Zero();
  s.history.twisting_moment = twisting ? d.uniform(-2.0, 2.0) * fn * lever : 0.0;
  return s;
}

struct Result {
  Vec3 force1, torque1, torque2;
  ContactHistory history;
  double elastic_normal = 0, elastic_tangential = 0, elastic_rolling = 0, friction = 0, rolling_loss = 0;
  bool near_a_limit = false;  // within 1e-9 of the Coulomb or a moment limit
};

template <bool Rolling, bool Twisting>
Result scalar_path(const State& s) {
  const double distance = std::sqrt(s.branch.squaredNorm());
  const ContactKinematics k =
      sphere_sphere_kinematics(s.branch, distance, s.r1, s.r2, Vec3::Zero(), s.dv, s.w1, s.w2, s.dt);
  const ContactStiffness stiffness = sphere_sphere_stiffness(s.pair, s.young1, s.r1, s.young2, s.r2);
  Result r;
  r.history = s.history;
  // The trial forces before the limits (to keep the states off them).
  {
    Vec3 ft = s.history.shear_force;
    rotate_with_contact(ft, k);
    ft -= stiffness.tangential * k.shear_increment;
    const double limit = stiffness.normal * k.overlap * stiffness.tan_friction;
    r.near_a_limit |= std::abs(ft.norm() / limit - 1.0) < 1e-9;
    if (Rolling && stiffness.rolling_limit >= 0.0) {
      Vec3 m = s.history.rolling_moment;
      rotate_with_contact(m, k);
      m -= stiffness.rolling * (k.relative_rotation - k.normal.dot(k.relative_rotation) * k.normal);
      r.near_a_limit |= std::abs(m.norm() / (stiffness.rolling_limit * stiffness.normal * k.overlap) - 1.0) < 1e-9;
    }
    if (Twisting && stiffness.twisting_limit >= 0.0) {
      const double mt = s.history.twisting_moment - stiffness.twisting * k.normal.dot(k.relative_rotation);
      r.near_a_limit |= std::abs(std::abs(mt) / (stiffness.twisting_limit * stiffness.normal * k.overlap) - 1.0) < 1e-9;
    }
  }
  const ContactResponse response = evaluate_contact<Rolling, Twisting>(k, stiffness, r.history);
  // Torques from the lever arms to the contact point in the middle of the
  // overlap: body 1's arm +(r1 − Δ/2) n carries f1, body 2's −(r2 − Δ/2) n
  // carries −f1; the couple is +c on 2 and −c on 1.
  const Vec3 n_cross_f = k.normal.cross(response.force_on_1);
  r.force1 = response.force_on_1;
  r.torque1 = (s.r1 - 0.5 * k.overlap) * n_cross_f - response.couple_on_2;
  r.torque2 = (s.r2 - 0.5 * k.overlap) * n_cross_f + response.couple_on_2;
  const ContactElasticEnergy e = contact_elastic_energy(stiffness, k.overlap, r.history);
  r.elastic_normal = e.normal;
  r.elastic_tangential = e.tangential;
  r.elastic_rolling = e.rolling + e.twisting;
  r.friction = response.friction_dissipation;
  r.rolling_loss = response.rolling_dissipation;
  return r;
}

void gather(lanes::PairBlock& b, lanes::PairParameters& p, int e, const State& s) {
  b.bx[e] = s.branch.x(), b.by[e] = s.branch.y(), b.bz[e] = s.branch.z();
  b.d2[e] = s.branch.squaredNorm();
  b.dvx[e] = s.dv.x(), b.dvy[e] = s.dv.y(), b.dvz[e] = s.dv.z();
  b.w1x[e] = s.w1.x(), b.w1y[e] = s.w1.y(), b.w1z[e] = s.w1.z();
  b.w2x[e] = s.w2.x(), b.w2y[e] = s.w2.y(), b.w2z[e] = s.w2.z();
  b.r1[e] = s.r1, b.r2[e] = s.r2;
  b.k1[e] = particle_normal_stiffness(s.young1, s.r1);
  b.k2[e] = particle_normal_stiffness(s.young2, s.r2);
  b.ftx[e] = s.history.shear_force.x(), b.fty[e] = s.history.shear_force.y(), b.ftz[e] = s.history.shear_force.z();
  b.mrx[e] = s.history.rolling_moment.x(), b.mry[e] = s.history.rolling_moment.y(),
  b.mrz[e] = s.history.rolling_moment.z();
  b.mt[e] = s.history.twisting_moment;
  p.set(e, s.pair, std::tan(s.pair.friction_angle));
}

void expect_close(const Vec3& lanes_value, const Vec3& scalar_value, double scale, const std::string& what) {
  EXPECT_LE((lanes_value - scalar_value).norm(), 1e-11 * scale)
      << what << ": lanes " << lanes_value.transpose() << ", scalar " << scalar_value.transpose();
}
void expect_close(double lanes_value, double scalar_value, double scale, const std::string& what) {
  EXPECT_LE(std::abs(lanes_value - scalar_value), 1e-11 * scale)
      << what << ": lanes " << lanes_value << ", scalar " << scalar_value;
}

template <bool Rolling, bool Twisting, bool Energy>
void compare_paths(int n_blocks) {
  Draw draw;
  int n_compared = 0, n_sliding = 0;
  for (int block_index = 0; block_index < n_blocks; ++block_index) {
    lanes::PairBlock block;
    lanes::PairParameters parameters;
    State states[lanes::kLanes];
    Result expected[lanes::kLanes];
    const double dt = draw.uniform(1e-6, 5e-5);  // one per block, as in the kernel
    for (int e = 0; e < lanes::kLanes; ++e) {
      do {
        states[e] = draw_state(draw, Rolling, Twisting);
        states[e].dt = dt;
        expected[e] = scalar_path<Rolling, Twisting>(states[e]);
      } while (expected[e].near_a_limit);
      gather(block, parameters, e, states[e]);
    }
    lanes::compute_block(block, parameters, dt, 4 * Rolling + 2 * Twisting + Energy);
    for (int e = 0; e < lanes::kLanes; ++e) {
      const Result& x = expected[e];
      const std::string what = "block " + std::to_string(block_index) + " lane " + std::to_string(e);
      const double force_scale = x.force1.norm();
      const double torque_scale = force_scale * (states[e].r1 + states[e].r2) + x.history.rolling_moment.norm() +
                                  std::abs(x.history.twisting_moment);
      expect_close(Vec3(block.f1x[e], block.f1y[e], block.f1z[e]), x.force1, force_scale, what + " force on 1");
      expect_close(Vec3(block.t1x[e], block.t1y[e], block.t1z[e]), x.torque1, torque_scale, what + " torque on 1");
      expect_close(Vec3(block.t2x[e], block.t2y[e], block.t2z[e]), x.torque2, torque_scale, what + " torque on 2");
      expect_close(Vec3(block.ftx[e], block.fty[e], block.ftz[e]), x.history.shear_force, force_scale,
                   what + " F_T history");
      expect_close(Vec3(block.mrx[e], block.mry[e], block.mrz[e]), x.history.rolling_moment, torque_scale,
                   what + " M_r history");
      expect_close(block.mt[e], x.history.twisting_moment, torque_scale, what + " M_tw history");
      if constexpr (Energy) {
        // (a slip's "dissipation" can be negative: the energy a dropping
        // limit releases is counted where the spring slipped, energy.hpp)
        const double energy_scale = x.elastic_normal + x.elastic_tangential + x.elastic_rolling +
                                    std::abs(x.friction) + std::abs(x.rolling_loss) + 1e-300;
        expect_close(block.elastic_normal[e], x.elastic_normal, energy_scale, what + " normal energy");
        expect_close(block.elastic_tangential[e], x.elastic_tangential, energy_scale, what + " tangential energy");
        expect_close(block.elastic_rolling[e], x.elastic_rolling, energy_scale, what + " rolling energy");
        expect_close(block.friction_dissipation[e], x.friction, energy_scale, what + " friction dissipation");
        expect_close(block.rolling_dissipation[e], x.rolling_loss, energy_scale, what + " rolling dissipation");
      }
      ++n_compared;
      n_sliding += x.friction != 0.0;
    }
  }
  // The draw must exercise both sides of the Coulomb limit.
  EXPECT_EQ(n_compared, n_blocks * lanes::kLanes);
  EXPECT_GT(n_sliding, n_compared / 10);
  EXPECT_LT(n_sliding, n_compared * 9 / 10);
}

TEST(ContactLawLanes, TheKernelIsTheScalarLaw) { compare_paths<false, false, false>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithEnergy) { compare_paths<false, false, true>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithRolling) { compare_paths<true, false, false>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithRollingAndEnergy) { compare_paths<true, false, true>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithTwisting) { compare_paths<false, true, true>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithRollingAndTwisting) { compare_paths<true, true, false>(250); }
TEST(ContactLawLanes, TheKernelIsTheScalarLawWithEverything) { compare_paths<true, true, true>(250); }

}  // namespace
}  // namespace fdcosim::dem
