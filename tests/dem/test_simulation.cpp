// Whole-simulation properties of the DEM core: contact history survives
// neighbour-list rebuilds and particle removal, repeated runs are identical,
// the energy balance closes over a deposition, and a grain that becomes
// non-finite stops the run in that step, named. The pull's guards
// (Simulation::set_overlap_limit, set_tunnelled_limit): a grain fast enough
// to press a contact deeper than the limit, two grains overlapping deeper
// than it, and a grain that tunnelled through a wall stop the run, named;
// an overlap past the warning level is reported once, named.
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace fdcosim::dem {
namespace {

using testing::degrees;

PairProperties paper_soil() { return PairProperties{}; }  // Table 2: α 0.7, 45°, β_r 0.15, η_r 1
PairProperties frictional_wall() {
  PairProperties p;
  p.friction_angle = degrees(20.0);
  return p;
}

const Vec3 kBoxLower(0, 0, 0), kBoxUpper(0.15, 0.15, 0.3);

// 288 spheres on a loose lattice inside a 0.15 × 0.15 × 0.3 m box, falling
// under gravity onto the floor: the deposition scene of these tests.
std::unique_ptr<Simulation> deposition(int threads, bool track_energy, bool with_spectator) {
  MaterialTable materials = testing::soil_and_wall(paper_soil(), frictional_wall());
  ParticleStore p = testing::sphere_cloud(materials, 6, 6, 8, 0.025, 7);
  if (with_spectator) {  // a held sphere near the top, touching nothing
    p.add_sphere(Vec3(0.07, 0.07, 0.28), 0.005, 0, materials);
    p.inverse_mass.back() = 0.0;
  }
  SimulationSettings settings;
  settings.threads = threads;
  settings.track_energy = track_energy;
  settings.energy_sample_interval = track_energy ? 1000 : 0;
  auto sim = std::make_unique<Simulation>(std::move(p), std::move(materials), settings);
  testing::add_box_walls(*sim, kBoxLower, kBoxUpper, 1);
  return sim;
}

std::map<std::uint32_t, std::pair<Vec3, Vec3>> forces_by_id(const Simulation& sim) {
  std::map<std::uint32_t, std::pair<Vec3, Vec3>> out;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.force[i], p.torque[i]};
  return out;
}

// The tangential force and rolling moment are history (eq. 2, 6): if a
// rebuild lost them, the forces right after it would differ from those of an
// identical run without the rebuild by up to μ F_N. With the history carried
// over, the two runs compute the same contacts from the same state, so the
// forces agree to rounding (1e-12 of the largest force). Removing a sphere
// that touches nothing renumbers every later slot on the way.
TEST(Simulation, HistorySurvivesRebuildAndRenumbering) {
  auto reference = deposition(1, false, true);
  auto rebuilt = deposition(1, false, true);
  reference->run(26000);  // 0.29 s: the bed has formed, most spheres in contact
  rebuilt->run(26000);
  ASSERT_GT(reference->n_pair_contacts(), 100u);
  std::vector<char> keep(rebuilt->particles().size(), 1);
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (rebuilt->particles().id[i] == 288) keep[i] = 0;  // the spectator
  const std::int64_t rebuilds_before = rebuilt->n_rebuilds();
  rebuilt->remove_particles(keep);
  EXPECT_EQ(rebuilt->n_rebuilds(), rebuilds_before + 1);
  reference->step();
  rebuilt->step();
  const auto a = forces_by_id(*reference), b = forces_by_id(*rebuilt);
  double largest = 0.0;
  for (const auto& [id, ft] : a) largest = std::max(largest, ft.first.norm());
  ASSERT_GT(largest, 0.0);
  for (const auto& [id, ft] : b) {
    ASSERT_TRUE(a.count(id));
    EXPECT_LT((ft.first - a.at(id).first).norm(), 1e-12 * largest) << "particle " << id;
    EXPECT_LT((ft.second - a.at(id).second).norm(), 1e-12 * largest * 0.01) << "particle " << id;
  }
  EXPECT_EQ(b.size() + 1, a.size());
}

// Same thread count, same input: the force sums run in a fixed order (row
// ranges, halo buffers added in thread order), so repeated runs agree bit
// for bit, with one thread and with two.
TEST(Simulation, RepeatedRunsAreIdentical) {
  for (int threads : {1, 2}) {
    auto first = deposition(threads, false, false);
    auto second = deposition(threads, false, false);
    first->run(12000);  // into the impacts of the deposition
    second->run(12000);
    const auto& p = first->particles();
    const auto& q = second->particles();
    ASSERT_EQ(p.size(), q.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(p.id[i], q.id[i]);
      EXPECT_EQ(p.position[i], q.position[i]) << "threads " << threads << " slot " << i;
      EXPECT_EQ(p.angular_velocity[i], q.angular_velocity[i]);
    }
  }
}

// Energy balance over a deposition (0.25 s, the bed comes to rest): kinetic +
// elastic + dissipated (friction, rolling, local damping) equals the work of
// gravity. Every work term uses the mid-step velocity, so only the elastic
// energy carries leapfrog's O((ω dt)²) error: the balance closes to well under
// 1 % of the gravity work (the coupled balance's tolerance, docs/stability.md).
TEST(Simulation, EnergyBalanceClosesOverADeposition) {
  auto sim = deposition(1, true, false);
  const auto steps = static_cast<std::int64_t>(0.25 / sim->timestep());
  double worst = 0.0;
  for (std::int64_t s = 0; s < steps; ++s) {
    sim->step();
    worst = std::max(worst, std::abs(sim->energy().balance_error()));
  }
  const EnergyLedger& e = sim->energy();
  ASSERT_GT(e.gravity_work, 0.0);
  EXPECT_GT(e.friction_dissipated, 0.0);
  EXPECT_GT(e.rolling_dissipated, 0.0);
  EXPECT_GT(e.damping_dissipated, 0.0);
  EXPECT_LT(worst, 0.01 * e.gravity_work);
  EXPECT_LT(std::abs(e.balance_error()), 0.01 * e.gravity_work);
  // the time series holds a row every 1000 steps, the last one equal to the ledger
  ASSERT_EQ(sim->energy_series().size(), static_cast<std::size_t>(steps / 1000));
  EXPECT_EQ(sim->energy_series().back().step, (steps / 1000) * 1000);
  std::cout << "deposition: gravity work " << e.gravity_work << " J, balance error "
            << e.balance_error() << " J (worst " << worst << " J), kinetic " << e.kinetic()
            << " elastic " << e.elastic() << " friction " << e.friction_dissipated << " rolling "
            << e.rolling_dissipated << " damping " << e.damping_dissipated << "\n";
}

// A NaN anywhere must stop the run within the step that made it, naming the
// grain, and not be carried on into the contacts and the results: a grain's
// velocity set to NaN (as a blow-up would leave it) makes its next position
// NaN, and that step throws with the grain's id. Without the check the NaN
// travels until the next neighbour-list rebuild, many steps later.
TEST(Simulation, ANonFiniteGrainStopsTheStepNamingIt) {
  auto sim = deposition(2, false, false);
  sim->run(20);
  ParticleStore& p = sim->particles();
  const std::size_t slot = p.size() / 2;
  const std::uint32_t id = p.id[slot];
  p.velocity[slot].x() = std::numeric_limits<double>::quiet_NaN();
  const std::int64_t step = sim->step_index();
  try {
    sim->step();
    FAIL() << "a NaN velocity passed a step";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("grain " + std::to_string(id) + " "), std::string::npos) << what;
    EXPECT_NE(what.find("in step " + std::to_string(step)), std::string::npos) << what;
  }
}

// A single grain flying at a rigid wall (K_N = 2 E r, eq. 4; no gravity, no
// damping): its deepest overlap is v sqrt(m / K_N), so at the guard's speed
// it is the limit f r exactly. At 0.9 of that speed the grain bounces with
// the guard on, and its deepest overlap is 0.9 f r within 1 % (dt = 2 µs,
// some 95 steps in contact: the leapfrog's energy error (ω dt)²/8 and the
// sampling of the peak are below 1e-3); at 1.1 the step stops before the
// impact, naming the grain and the speed.
std::unique_ptr<Simulation> grain_towards_wall(double speed) {
  MaterialTable materials = testing::soil_and_wall(paper_soil(), PairProperties{});
  ParticleStore p;
  p.add_sphere(Vec3(0.05, 0.05, 0.011), 0.01, 0, materials);
  p.velocity[0] = Vec3(0, 0, -speed);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  settings.integrator.local_damping = 0.0;
  settings.timestep = 2e-6;
  auto sim = std::make_unique<Simulation>(std::move(p), std::move(materials), settings);
  sim->add_boundary(std::make_unique<PlanarWall>("floor", Vec3(0, 0, 0), Vec3(0, 0, 1), 1));
  return sim;
}

double guard_speed(double fraction) {
  const double pi = 3.14159265358979323846;
  return fraction * std::sqrt(3.0 / (2.0 * pi)) * std::sqrt(150e6 / 2720.0);  // the header's formula
}

TEST(Simulation, AGrainAtTheGuardSpeedWouldOverlapByTheLimit) {
  const double limit = 0.1;
  auto sim = grain_towards_wall(0.9 * guard_speed(limit));
  sim->set_overlap_limit(limit);
  double deepest = 0.0;
  for (int n = 0; n < 400; ++n) {
    sim->step();  // the guard does not fire below its speed
    deepest = std::max(deepest, sim->particles().radius[0] - sim->particles().position[0].z());
  }
  EXPECT_GT(sim->particles().velocity[0].z(), 0.0) << "the grain bounced";
  EXPECT_NEAR(deepest / (0.9 * limit * 0.01), 1.0, 0.01);
}

TEST(Simulation, ARunawayGrainStopsTheStepNamingIt) {
  auto sim = grain_towards_wall(1.1 * guard_speed(0.1));
  sim->set_overlap_limit(0.1);
  const std::uint32_t id = sim->particles().id[0];
  try {
    sim->step();
    FAIL() << "a grain above the guard's speed passed a step";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("grain " + std::to_string(id) + " "), std::string::npos) << what;
    EXPECT_NE(what.find("m/s in step 0"), std::string::npos) << what;
  }
}

// Two grains of 10 mm, `depth` of the radius into each other, no gravity.
Simulation two_grains_overlapping(double depth) {
  MaterialTable materials = testing::soil_and_wall(paper_soil(), PairProperties{});
  ParticleStore p;
  p.add_sphere(Vec3(0.05, 0.05, 0.05), 0.01, 0, materials);
  p.add_sphere(Vec3(0.05 + 0.02 - depth * 0.01, 0.05, 0.05), 0.01, 0, materials);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  return Simulation(std::move(p), std::move(materials), settings);
}

// Two grains of 10 mm placed 1.5 mm into each other (0.15 of the radius,
// beyond the limit 0.1): the first step's rebuild finds them, and names both;
// at 0.05 of the radius the step runs.
TEST(Simulation, TwoGrainsOverlappingBeyondTheLimitStopTheStepNamingThem) {
  for (const double depth : {0.15, 0.05}) {
    Simulation sim = two_grains_overlapping(depth);
    sim.set_overlap_limit(0.1);
    if (depth < 0.1) {
      EXPECT_NO_THROW(sim.step());
      EXPECT_NEAR(sim.largest_overlap().ratio, depth, 0.01);  // one step of the two pushing apart
      continue;
    }
    try {
      sim.step();
      FAIL() << "grains overlapping by " << depth << " of their radius passed a step";
    } catch (const std::runtime_error& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("grains " + std::to_string(sim.particles().id[0]) + " and " +
                          std::to_string(sim.particles().id[1])),
                std::string::npos)
          << what;
      EXPECT_NE(what.find("beyond the limit 0.1"), std::string::npos) << what;
    }
  }
}

// The overlap monitor: two grains 0.07 of the radius into each other pass
// the warning level 0.05 (below the limit 0.1): the step runs, the warning
// names both grains once, and the run's largest overlap is kept with its
// step; at 0.03 there is no warning. The first step's rebuild measures it
// before the pair pushes apart, so the recorded ratio is the depth placed
// (to round-off of the positions, 1e-9).
TEST(Simulation, AnOverlapPastTheWarningLevelIsReportedOnceNamingTheGrains) {
  for (const double depth : {0.07, 0.03}) {
    Simulation sim = two_grains_overlapping(depth);
    sim.set_overlap_limit(0.1);
    std::vector<std::string> warnings;
    sim.set_overlap_warning(0.05, [&](const std::string& message) { warnings.push_back(message); });
    for (int step = 0; step < 3; ++step) EXPECT_NO_THROW(sim.step());
    EXPECT_NEAR(sim.largest_overlap_seen().overlap.ratio, depth, 1e-9);
    EXPECT_EQ(sim.largest_overlap_seen().step, 0);
    if (depth < 0.05) {
      EXPECT_TRUE(warnings.empty()) << warnings.front();
      continue;
    }
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("grains " + std::to_string(sim.particles().id[0]) + " and " +
                               std::to_string(sim.particles().id[1])),
              std::string::npos)
        << warnings[0];
    EXPECT_NE(warnings[0].find("past the warning level 0.05"), std::string::npos) << warnings[0];
  }
}

// A grain behind a wall (its centre 2 mm past the plane) has lost its
// contact: with the limit 0 the first step stops, naming the wall and the grain.
TEST(Simulation, ATunnelledGrainStopsTheStepNamingTheWall) {
  MaterialTable materials = testing::soil_and_wall(paper_soil(), PairProperties{});
  ParticleStore p;
  p.add_sphere(Vec3(0.05, 0.05, -0.002), 0.01, 0, materials);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  Simulation sim(std::move(p), std::move(materials), settings);
  sim.add_boundary(std::make_unique<PlanarWall>("floor", Vec3(0, 0, 0), Vec3(0, 0, 1), 1));
  sim.set_tunnelled_limit(0);
  try {
    sim.step();
    FAIL() << "a tunnelled grain passed a step";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("floor 1 (first: particle " + std::to_string(sim.particles().id[0]) + " is behind wall"),
              std::string::npos)
        << what;
  }
}

// Kinetic energy without work to pay for it (Simulation::
// kinetic_energy_growth_limit): the settled bed of the deposition, its step
// then raised to 8 times its stable one (4 times the leapfrog's limit 2/ω at the default safety 0.5), blows up a little more each step;
// the ledger sees the grains' kinetic energy pass 10 times what the start
// and the work since could have given, and the step stops with the energy,
// the work and the step named. At the stable step the same bed runs on
// (its kinetic energy stays orders of magnitude below the limit).
// Without the detector the unstable bed runs for as many steps without a
// word (no grain is NaN yet, and the pulls' speed guard is not on here).
TEST(Simulation, KineticEnergyWithoutWorkStopsTheStep) {
  for (const bool unstable : {true, false}) {
    for (const bool track : {true, false}) {
      if (!unstable && !track) continue;
      auto sim = deposition(1, false, false);
      sim->run(static_cast<std::int64_t>(0.3 / sim->timestep()));  // the bed settles
      sim->set_energy_tracking(track);
      const double stable = sim->timestep();
      if (unstable) sim->set_timestep(8.0 * stable);
      std::string message;
      std::int64_t steps = 0;
      try {
        for (; steps < 3000; ++steps) sim->step();
      } catch (const std::runtime_error& error) {
        message = error.what();
      }
      if (unstable && track) {
        EXPECT_NE(message.find("kinetic energy"), std::string::npos) << message;
        EXPECT_NE(message.find("the integration is unstable"), std::string::npos) << message;
        EXPECT_LT(steps, 3000);
        std::cout << "stopped after " << steps << " steps at 8x the stable step: " << message << "\n";
      } else if (unstable) {
        EXPECT_EQ(message.find("kinetic energy"), std::string::npos) << message;
      } else {
        EXPECT_TRUE(message.empty()) << message;
        EXPECT_LT(sim->energy().kinetic(), 1e-3 * Simulation::kinetic_energy_growth_limit *
                                               (sim->energy().initial + 1e-300) + 1.0);
      }
    }
  }
}

}  // namespace
}  // namespace fdcosim::dem
