// The contact law (paper eq. 1–8) on two spheres and on a sphere against a
// wall, checked against closed-form results.
#include "dem_test_scenes.hpp"

#include <fdcosim/dem/engine/contact_law.hpp>

#include <gtest/gtest.h>

namespace fdcosim::dem {
namespace {

using testing::kPi;

SimulationSettings still(double dt) {
  SimulationSettings s;
  s.integrator.gravity = Vec3::Zero();
  s.integrator.local_damping = 0.0;
  s.timestep = dt;
  s.threads = 1;
  return s;
}

// Eq. 1–4: F_N = K_N Δ with K_N = K1 K2 / (K1 + K2), K_i = 2 E_i r_i, for two
// different spheres and moduli. Exact up to rounding: tolerance 1e-12.
TEST(ContactLaw, NormalForceIsSeriesStiffnessTimesOverlap) {
  MaterialTable materials;
  const auto a = materials.add({"a", 150e6, 2720.0});
  const auto b = materials.add({"b", 40e6, 2000.0});
  const double r1 = 0.01, r2 = 0.006, overlap = 1.0e-4;
  ParticleStore p;
  p.add_sphere(Vec3(0, 0, 0), r1, a, materials);
  p.add_sphere(Vec3(r1 + r2 - overlap, 0, 0), r2, b, materials);
  Simulation sim(std::move(p), std::move(materials), still(1e-9));
  sim.step();
  const double k1 = 2 * 150e6 * r1, k2 = 2 * 40e6 * r2;
  const double expected = k1 * k2 / (k1 + k2) * overlap;
  const auto& q = sim.particles();
  for (std::size_t i = 0; i < 2; ++i) {
    const double sign = q.id[i] == 0 ? -1.0 : 1.0;  // sphere 0 pushed to -x, sphere 1 to +x
    EXPECT_NEAR(q.force[i].x(), sign * expected, 1e-12 * expected);
    EXPECT_NEAR(q.force[i].y(), 0.0, 1e-12 * expected);
    EXPECT_NEAR(q.force[i].z(), 0.0, 1e-12 * expected);
  }
  EXPECT_EQ(sim.n_pair_contacts(), 1u);
}

// The three wall conventions (material.hpp, WallStiffness): a sphere of radius
// r pressed Δ into a plane of the same modulus gets F_N = 2ErΔ (rigid, paper
// §2.3), ErΔ (YADE box: wall as a sphere of radius r) and 4/3 ErΔ (YADE
// facet: radius 2r). Exact: tolerance 1e-12.
TEST(ContactLaw, WallStiffnessConventions) {
  const double r = 0.0075, overlap = 2e-5, E = 150e6;
  const std::pair<WallStiffness, double> cases[] = {{WallStiffness::rigid, 2 * E * r},
                                                    {WallStiffness::yade_box, E * r},
                                                    {WallStiffness::yade_facet, 4.0 / 3.0 * E * r}};
  for (const auto& [form, kn] : cases) {
    PairProperties wall_pair;
    wall_pair.wall_stiffness = form;
    MaterialTable materials = testing::soil_and_wall({}, wall_pair);
    ParticleStore p;
    p.add_sphere(Vec3(0, 0, r - overlap), r, 0, materials);
    Simulation sim(std::move(p), std::move(materials), still(1e-9));
    sim.add_boundary(std::make_unique<PlanarWall>("floor", Vec3::Zero(), Vec3::UnitZ(), 1));
    sim.step();
    EXPECT_NEAR(sim.particles().force[0].z(), kn * overlap, 1e-12 * kn * overlap);
    EXPECT_NEAR(sim.boundary(0).force().z(), -kn * overlap, 1e-12 * kn * overlap);
  }
}

// A wall with a circular opening (PlanarWall::set_opening, the laboratory
// box's front wall the pipe leaves through): a sphere whose foot falls
// outside the opening meets the plane as before (F = 2 E r Δ along the
// normal); one whose foot falls inside meets the rim, the circle of the
// plane, at the point nearest its centre, with F = 2 E r Δ along the line
// from that point to the centre (Δ = r − |x − e|); one that fits through
// touches nothing and has not tunnelled. Exact: tolerance 1e-12.
TEST(ContactLaw, AWallWithAnOpeningPushesFromItsRim) {
  const double r = 0.01, overlap = 2e-5, E = 150e6, opening = 0.02, kn = 2 * E * r;
  const double s = (r - overlap) / std::sqrt(2.0);  // the centre 45 degrees off the rim, above the plane
  struct Case {
    Vec3 centre;
    Vec3 expected_force;
  };
  const Case cases[] = {
      {Vec3(0.05, 0.0, r - overlap), Vec3(0.0, 0.0, kn * overlap)},                      // on the solid plane
      {Vec3(opening - s, 0.0, s), kn * overlap * Vec3(-1.0, 0.0, 1.0) / std::sqrt(2.0)},  // against the rim
      {Vec3(0.0, 0.005, -0.5 * r), Vec3::Zero()},                                        // through the opening
  };
  for (const Case& c : cases) {
    MaterialTable materials = testing::soil_and_wall({}, {});
    ParticleStore p;
    p.add_sphere(c.centre, r, 0, materials);
    Simulation sim(std::move(p), std::move(materials), still(1e-9));
    auto& floor = static_cast<PlanarWall&>(
        sim.add_boundary(std::make_unique<PlanarWall>("floor", Vec3::Zero(), Vec3::UnitZ(), 1)));
    floor.set_opening(Vec3(0.0, 0.0, 0.3), opening);  // the centre is projected on the plane
    sim.step();
    const Vec3 f = sim.particles().force[0];
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f[a], c.expected_force[a], 1e-12 * kn * overlap) << "axis " << a;
    EXPECT_EQ(floor.n_tunnelled(), 0u);
    EXPECT_EQ(floor.n_contacts(), c.expected_force.norm() > 0.0 ? 1u : 0u);
  }
}

// An undamped head-on collision of two equal spheres is a half period of the
// linear spring K_N on the reduced mass m* = m/2: contact time π sqrt(m*/K_N)
// and restitution 1. With dt = T/4000 the contact time is resolved to 2.5e-4
// of itself and leapfrog's energy error is O((ω dt)²) ~ 1e-6, so 1e-3 holds.
TEST(ContactLaw, UndampedCollisionTimeAndRestitution) {
  const double r = 0.0075, E = 150e6, rho = 2720.0, speed = 0.1;
  const double m = 4.0 / 3.0 * kPi * r * r * r * rho;
  const double kn = 2 * E * r * 2 * E * r / (4 * E * r);
  const double contact_time = kPi * std::sqrt(0.5 * m / kn);
  MaterialTable materials = testing::soil_and_wall({}, {});
  ParticleStore p;
  p.add_sphere(Vec3(-r - 1e-5, 0, 0), r, 0, materials);
  p.add_sphere(Vec3(r + 1e-5, 0, 0), r, 0, materials);
  p.velocity[0] = Vec3(speed, 0, 0);
  p.velocity[1] = Vec3(-speed, 0, 0);
  const double dt = contact_time / 4000.0;
  Simulation sim(std::move(p), std::move(materials), still(dt));
  std::int64_t steps_in_contact = 0;
  bool touched = false;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    if (sim.n_pair_contacts() > 0) {
      ++steps_in_contact;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  EXPECT_NEAR(steps_in_contact * dt / contact_time, 1.0, 1e-3);
  const auto& q = sim.particles();
  const double separation_speed = std::abs(q.velocity[1].x() - q.velocity[0].x());
  EXPECT_NEAR(separation_speed / (2 * speed), 1.0, 1e-3);
}

// The kernel pieces directly: the tangential force grows by K_T δΔ_T (eq. 2)
// and is capped at F_N tan μ (eq. 5); the rolling moment grows by K_r δθ
// with K_r from eq. 8 (or YADE's r1 r2 K_T β_r) and is capped at eq. 7's
// η_r F_N (r1+r2)/2. Exact arithmetic on chosen numbers: tolerance 1e-12.
TEST(ContactLaw, TangentialAndRollingIncrementsAndLimits) {
  PairProperties pair;
  pair.friction_angle = testing::degrees(30.0);
  const double r1 = 0.01, r2 = 0.005, E = 150e6;
  const ContactStiffness s = sphere_sphere_stiffness(pair, E, r1, E, r2);
  const double kn = (2 * E * r1) * (2 * E * r2) / (2 * E * r1 + 2 * E * r2);
  EXPECT_NEAR(s.normal, kn, 1e-12 * kn);
  EXPECT_NEAR(s.tangential, 0.7 * kn, 1e-12 * kn);
  EXPECT_NEAR(s.rolling, 0.15 * 0.0075 * 0.0075 * 0.7 * kn, 1e-12 * s.rolling);
  EXPECT_NEAR(s.rolling_limit, 1.0 * 0.0075, 1e-15);
  PairProperties yade_pair = pair;
  yade_pair.rolling_stiffness_form = RollingStiffness::yade;
  yade_pair.rolling_limit_form = RollingLimit::yade;
  const ContactStiffness y = sphere_sphere_stiffness(yade_pair, E, r1, E, r2);
  EXPECT_NEAR(y.rolling, 0.15 * r1 * r2 * 0.7 * kn, 1e-12 * y.rolling);
  EXPECT_NEAR(y.rolling_limit, r2, 1e-15);

  ContactKinematics k;
  k.normal = Vec3::UnitX();
  k.overlap = 1e-5;
  k.frame_rotation = k.twist_rotation = Vec3::Zero();
  k.shear_increment = Vec3(0, 1e-9, 0);
  k.relative_rotation = Vec3(0, 0, 1e-7);
  ContactHistory h;
  ContactResponse out = evaluate_contact<true, false>(k, s, h);
  const double fn = kn * k.overlap;
  EXPECT_NEAR(h.shear_force.y(), -s.tangential * 1e-9, 1e-12 * s.tangential * 1e-9);
  EXPECT_NEAR(out.force_on_1.x(), -fn, 1e-12 * fn);
  EXPECT_NEAR(h.rolling_moment.z(), -s.rolling * 1e-7, 1e-12 * s.rolling * 1e-7);
  // a large slip: force capped at F_N tan μ, moment at η_r F_N r̄
  k.shear_increment = Vec3(0, 1e-3, 0);
  k.relative_rotation = Vec3(0, 0, 1.0);
  out = evaluate_contact<true, false>(k, s, h);
  EXPECT_NEAR(h.shear_force.norm(), fn * std::tan(pair.friction_angle), 1e-12 * fn);
  EXPECT_NEAR(h.rolling_moment.norm(), fn * 0.0075, 1e-12 * fn * 0.0075);
  EXPECT_GT(out.friction_dissipation, 0.0);
  EXPECT_GT(out.rolling_dissipation, 0.0);
}

}  // namespace
}  // namespace fdcosim::dem
