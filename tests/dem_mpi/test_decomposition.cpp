// The DEM's domain decomposition (domain_decomposition.hpp), run by ctest
// under `mpirun -np N` for N = 1, 2, 3, 4 (oversubscribed on a small
// machine). Every rank runs every test; rank 0 also runs the scene on its
// own, undistributed, as the reference, and compares.
//
// The physics: a bed of 2 400 grains in a box with a frictional floor,
// sheared (each layer thrown along x at ±0.8 m/s) while it falls under
// gravity, with rolling resistance and the energy ledger on. In 1 000 steps
// grains cross the cuts many times (migrations with their contact histories,
// grain–grain and grain–floor), contacts open and close across the cuts,
// and the walls' reactions are sums over the ranks.
//
// "The same answer": the distributed run sums each grain's forces in another
// order than the single rank does (a contact with a ghost is evaluated with
// the bodies the other way round, the walls' and the ledger's sums add the
// ranks' parts), so the two agree to round-off, not bit for bit. A granular
// flow amplifies round-off (each collision multiplies a difference): moving
// every coordinate of every grain by one unit in the last place moves them
// by 1e-5 of a radius after these 1 000 steps, and by a third of a radius
// after 4 000. So the bound is that reference, the same scene on one rank
// with every coordinate moved by one ulp: the decomposition may change a
// position, the floor's force or an energy by no more than 10 times what
// that does (measured: 1e-11 to 1e-9 of a radius, 1e-6 to 1e-4 of the
// reference's difference), and the contact count by no more.
#include <fdcosim/dem/engine/communicator.hpp>
#include <fdcosim/dem/engine/domain_decomposition.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>
#include <fdcosim/dem/engine/simulation.hpp>
#include <fdcosim/dem/engine/triangle_surface.hpp>
#include <fdcosim/dem/io/hdf5_file.hpp>
#include <fdcosim/dem/io/state_io.hpp>

#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <cstring>
#include <map>
#include <memory>
#include <random>

namespace fdcosim::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Vec3 kLower(0.0, 0.0, 0.0), kUpper(0.36, 0.2, 0.5);
constexpr double kRadius = 0.01;  // mean; ±20 %

Communicator& world() { return Communicator::world(); }

struct Scene {
  std::unique_ptr<Simulation> sim;
};

// The bed: a jittered lattice of grains, each layer thrown along ±x.
// The soil (paper Table 2) and a rough wall material (30°, no rolling
// resistance): grains slide on it with a history.
MaterialTable soil_and_rough_wall() {
  PairProperties soil;
  soil.friction_angle = 45.0 * kPi / 180.0;
  PairProperties rough = soil;
  rough.friction_angle = 30.0 * kPi / 180.0;
  rough.rolling = false;
  return testing::soil_and_wall(soil, rough);
}
constexpr std::uint16_t kSand = 0, kWall = 1;

std::unique_ptr<Simulation> make_bed(int threads, bool energy) {
  MaterialTable materials = soil_and_rough_wall();
  const std::uint16_t sand = kSand, wall = kWall;
  ParticleStore grains;
  std::mt19937_64 random(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double spacing = 2.05 * kRadius;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 16; ++i) {
        const Vec3 x(kLower.x() + (i + 0.75) * spacing + 0.02 * kRadius * unit(random),
                     kLower.y() + (j + 0.75) * spacing + 0.02 * kRadius * unit(random),
                     kLower.z() + (k + 0.6) * spacing);
        const std::size_t slot = grains.add_sphere(x, kRadius * (1.0 + 0.02 * unit(random)), sand, materials);
        grains.velocity[slot] = Vec3((k % 2 ? 2.0 : -2.0) + 0.5 * unit(random), 0.5 * unit(random), 0.5 * unit(random));
      }
  SimulationSettings settings;
  settings.integrator.gravity = Vec3(0, 0, -9.81);
  settings.integrator.local_damping = 0.1;
  settings.threads = threads;
  settings.timestep_safety = 0.5;
  settings.track_energy = energy;
  auto sim = std::make_unique<Simulation>(std::move(grains), std::move(materials), settings);
  testing::add_box_walls(*sim, kLower, kUpper, wall);
  return sim;
}

struct GrainState {
  Vec3 position, velocity, angular_velocity;
  double radius;
};

// Every rank's own grains, by id, on rank 0 (empty elsewhere).
std::map<std::uint32_t, GrainState> gather(const Simulation& sim) {
  std::vector<char> mine;
  const ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < sim.n_owned(); ++i) {
    const double values[10] = {p.position[i].x(),         p.position[i].y(),         p.position[i].z(),
                               p.velocity[i].x(),         p.velocity[i].y(),         p.velocity[i].z(),
                               p.angular_velocity[i].x(), p.angular_velocity[i].y(), p.angular_velocity[i].z(),
                               p.radius[i]};
    const std::size_t at = mine.size();
    mine.resize(at + sizeof(std::uint32_t) + sizeof values);
    std::memcpy(mine.data() + at, &p.id[i], sizeof(std::uint32_t));
    std::memcpy(mine.data() + at + sizeof(std::uint32_t), values, sizeof values);
  }
  std::map<std::uint32_t, GrainState> all;
  // a run that is not distributed is this rank's alone: nothing to gather
  const auto parts = sim.distributed() ? world().gather(mine, 0) : std::vector<std::vector<char>>{mine};
  for (const auto& part : parts) {
    const std::size_t record = sizeof(std::uint32_t) + 10 * sizeof(double);
    for (std::size_t at = 0; at + record <= part.size(); at += record) {
      std::uint32_t id;
      double v[10];
      std::memcpy(&id, part.data() + at, sizeof id);
      std::memcpy(v, part.data() + at + sizeof id, sizeof v);
      all[id] = {Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]), Vec3(v[6], v[7], v[8]), v[9]};
    }
  }
  return all;
}

double floor_force(Simulation& sim) {
  return -sim.boundary(4).force().z();  // add_box_walls: the lower wall of z is the fifth
}

struct Summary {
  std::map<std::uint32_t, GrainState> grains;
  double floor = 0.0;
  EnergyLedger energy;
  std::uint64_t contacts = 0;
  double mean_overlap = 0.0;
};

Summary summarise(Simulation& sim) {
  Summary s;
  s.grains = gather(sim);
  s.floor = floor_force(sim);
  s.energy = sim.energy();
  const auto statistics = sim.contact_statistics();
  s.contacts = statistics.pair_contacts + statistics.boundary_contacts;
  s.mean_overlap = statistics.mean_pair_overlap;
  return s;
}

double largest_position_difference(const Summary& a, const Summary& b) {
  double largest = 0.0;
  for (const auto& [id, state] : a.grains) {
    const auto it = b.grains.find(id);
    if (it == b.grains.end()) return INFINITY;
    largest = std::max(largest, (state.position - it->second.position).norm() / state.radius);
  }
  return largest;
}

constexpr int kSteps = 1000;

// perturbed: every coordinate of every grain moved by one unit in the last
// place, up or down at random: what round-off does, amplified by the flow
Summary run_alone(int threads, bool perturbed = false) {
  auto sim = make_bed(threads, true);
  if (perturbed) {
    std::mt19937_64 random(7);
    for (auto& x : sim->particles().position)
      for (int a = 0; a < 3; ++a) x[a] = std::nextafter(x[a], (random() & 1) ? INFINITY : -INFINITY);
  }
  sim->run(kSteps);
  return summarise(*sim);
}

TEST(Decomposition, DistributedRunEqualsOneRankToRoundOff) {
  auto sim = make_bed(1, true);
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  sim->run(kSteps);
  const Summary distributed = summarise(*sim);
  const auto& traffic = sim->decomposition()->traffic();
  const std::uint64_t migrated = world().sum(traffic.migrated);
  if (world().rank() != 0) return;
  const Summary one = run_alone(1), two_threads = run_alone(2), perturbed = run_alone(1, true);
  ASSERT_EQ(distributed.grains.size(), one.grains.size()) << "a grain was lost or doubled";
  if (world().size() > 1) {
    EXPECT_GE(migrated, 10u) << "the scene should make grains cross the cuts";
  }
  const double threads_difference = largest_position_difference(one, two_threads);
  const double difference = largest_position_difference(one, distributed);
  std::printf("round-off reference (every coordinate moved 1 ulp): %.3e radii, floor %.9e N, contacts %llu\n",
              largest_position_difference(one, perturbed), perturbed.floor,
              static_cast<unsigned long long>(perturbed.contacts));
  std::printf("ranks %d: largest position difference %.3e radii (1 vs 2 threads: %.3e), %llu migrations; floor %.9e / %.9e N; "
              "contacts %llu / %llu; mean overlap %.3e radii; kinetic %.9e / %.9e J; dissipated %.9e / %.9e J\n",
              world().size(), difference, threads_difference, static_cast<unsigned long long>(migrated),
              distributed.floor, one.floor, static_cast<unsigned long long>(distributed.contacts),
              static_cast<unsigned long long>(one.contacts), one.mean_overlap / kRadius, distributed.energy.kinetic(),
              one.energy.kinetic(), distributed.energy.dissipated(), one.energy.dissipated());
  const double roundoff = largest_position_difference(one, perturbed);
  EXPECT_LE(difference, 10.0 * roundoff);
  auto relative = [](double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); };
  auto bound = [&](double perturbed_value, double value) { return 10.0 * relative(perturbed_value, value) + 1e-14; };
  EXPECT_LE(relative(distributed.floor, one.floor), bound(perturbed.floor, one.floor));
  EXPECT_LE(relative(distributed.energy.kinetic(), one.energy.kinetic()),
            bound(perturbed.energy.kinetic(), one.energy.kinetic()));
  EXPECT_LE(relative(distributed.energy.dissipated(), one.energy.dissipated()),
            bound(perturbed.energy.dissipated(), one.energy.dissipated()));
  const auto count_difference = [](std::uint64_t a, std::uint64_t b) { return a > b ? a - b : b - a; };
  EXPECT_LE(count_difference(distributed.contacts, one.contacts), count_difference(perturbed.contacts, one.contacts));
}

// A frictional pipe surface pulled along x through a bed of grains: the
// grains it drags cross the cuts with their contact histories on the
// surface (a triangle and the last normal each), the surface's reaction is a
// sum over the ranks. The same bound as above: the same scene on one rank
// with every coordinate moved by one ulp.
const Vec3 kPipeAxis(0.0, 0.1, 0.1);
constexpr double kPipeRadius = 0.03;

std::unique_ptr<Simulation> make_pulled_pipe(bool perturbed) {
  MaterialTable materials = soil_and_rough_wall();  // the pipe of the rough material
  const std::uint16_t sand = kSand, wall = kWall;
  ParticleStore grains;
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double spacing = 2.05 * kRadius;
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 17; ++i) {
        const Vec3 x((i + 0.6) * spacing, (j + 0.6) * spacing, (k + 0.6) * spacing);
        const double r = kRadius * (1.0 + 0.02 * unit(random));
        if (std::hypot(x.y() - kPipeAxis.y(), x.z() - kPipeAxis.z()) < kPipeRadius + 3.1 * kRadius) continue;
        const std::size_t slot = grains.add_sphere(x, r, sand, materials);
        grains.velocity[slot] = 0.2 * Vec3(unit(random), unit(random), unit(random));
      }
  // rings of grains around the pipe, which it drags once they rest on it
  for (int i = 0; i < 17; ++i)
    for (int k = 0; k < 12; ++k) {
      const double angle = 2.0 * kPi * (k + 0.5 * (i % 2)) / 12.0;
      const double rho = kPipeRadius + 1.001 * kRadius;  // just clear of the vertices: gravity brings them on
      grains.add_sphere(Vec3((i + 0.6) * spacing, kPipeAxis.y() + rho * std::cos(angle), kPipeAxis.z() + rho * std::sin(angle)),
                        kRadius, sand, materials);
    }
  if (perturbed) {
    std::mt19937_64 flip(7);
    for (auto& x : grains.position)
      for (int a = 0; a < 3; ++a) x[a] = std::nextafter(x[a], (flip() & 1) ? INFINITY : -INFINITY);
  }
  SimulationSettings settings;
  settings.integrator.gravity = Vec3(0, 0, -9.81);
  settings.integrator.local_damping = 0.1;
  settings.threads = 1;
  settings.timestep_safety = 0.5;
  auto sim = std::make_unique<Simulation>(std::move(grains), std::move(materials), settings);
  const Vec3 upper(17 * spacing + 0.004, 9 * spacing + 0.004, 9 * spacing + 0.004);
  testing::add_box_walls(*sim, kLower, upper, wall);
  TriangleSurface pipe = make_cylinder_surface("pipe", Vec3(0.0, kPipeAxis.y(), kPipeAxis.z()), Vec3::UnitX(),
                                               upper.x(), kPipeRadius, 48, 12, wall);
  std::vector<Vec3> velocities(pipe.n_vertices(), Vec3(1.0, 0.0, 0.0));  // pulled at 1 m/s
  pipe.set_vertices(pipe.positions(), velocities);
  pipe.set_advance_with_velocities(true);
  sim->add_boundary(std::make_unique<TriangleSurface>(std::move(pipe)));
  return sim;
}

TEST(Decomposition, PulledPipeEqualsOneRankToRoundOff) {
  const Vec3 upper(17 * 2.05 * kRadius + 0.004, 9 * 2.05 * kRadius + 0.004, 9 * 2.05 * kRadius + 0.004);
  auto sim = make_pulled_pipe(false);
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, upper));
  sim->run(kSteps);
  const Summary distributed = summarise(*sim);
  const Vec3 drag = sim->boundary(6).force();  // the ranks' sum
  const std::uint64_t migrated = world().sum(sim->decomposition()->traffic().migrated);
  if (world().rank() != 0) return;
  auto one_sim = make_pulled_pipe(false), perturbed_sim = make_pulled_pipe(true);
  one_sim->run(kSteps);
  perturbed_sim->run(kSteps);
  const Summary one = summarise(*one_sim), perturbed = summarise(*perturbed_sim);
  const double one_drag = one_sim->boundary(6).force().x(), perturbed_drag = perturbed_sim->boundary(6).force().x();
  const double difference = largest_position_difference(one, distributed);
  const double roundoff = largest_position_difference(one, perturbed);
  std::printf("ranks %d, pulled pipe: largest position difference %.3e radii (1 ulp: %.3e), %llu migrations; "
              "drag %.9e / %.9e N (1 ulp: %.9e N); surface contacts %zu / %zu\n",
              world().size(), difference, roundoff, static_cast<unsigned long long>(migrated), drag.x(), one_drag,
              perturbed_drag, sim->boundary(6).n_contacts(), one_sim->boundary(6).n_contacts());
  ASSERT_EQ(distributed.grains.size(), one.grains.size()) << "a grain was lost or doubled";
  // the grains resting on the pipe (about 8, 11 g each) dragged at tan 30°: about 0.5 N
  EXPECT_GT(std::abs(one_drag), 0.1) << "the pipe should drag the grains resting on it";
  EXPECT_GE(one_sim->boundary(6).n_contacts(), 4u);
  EXPECT_LE(difference, 10.0 * roundoff);
  EXPECT_LE(std::abs(drag.x() - one_drag), 10.0 * std::abs(perturbed_drag - one_drag) + 1e-12 * std::abs(one_drag));
  EXPECT_EQ(sim->boundary(6).n_contacts(), one_sim->boundary(6).n_contacts());
}

// A state saved by a distributed run loads on one rank and on the same
// ranks, and either continues as the run that was not interrupted did, to
// the same round-off bound (saving makes the run rebuild its neighbour list
// at the next step, which changes its sums' order as a rank count does).
// The file holds the grains in the order of their ids, whatever the ranks.
TEST(Decomposition, StateSavedOnRanksRestartsOnOneRankAndOnTheRanks) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("fdcosim_test_mpi_state_" + std::to_string(world().size()) + ".h5")).string();
  auto straight = make_bed(1, true);
  straight->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  straight->run(kSteps);
  const Summary uninterrupted = summarise(*straight);
  auto saving = make_bed(1, true);
  saving->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  saving->run(kSteps / 2);
  save_state(*saving, path);
  auto restarted = make_bed(1, true);
  restarted->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  load_state(*restarted, path);
  restarted->run(kSteps - kSteps / 2);
  const Summary on_ranks = summarise(*restarted);
  if (world().rank() != 0) return;
  {  // the file's grains: every one, in the order of their ids
    const Hdf5File file(path, Hdf5File::Mode::read);
    const std::vector<std::uint64_t> ids = file.read_uint64("/state/particles/id");
    ASSERT_EQ(ids.size(), uninterrupted.grains.size());
    EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  }
  auto alone = make_bed(1, true);
  load_state(*alone, path);
  alone->run(kSteps - kSteps / 2);
  const Summary on_one = summarise(*alone);
  const Summary one = run_alone(1), perturbed = run_alone(1, true);
  const double roundoff = largest_position_difference(one, perturbed);
  std::printf("ranks %d, state saved at step %d: restarted on one rank %.3e radii, on %d ranks %.3e radii from the "
              "run not interrupted (1 ulp: %.3e)\n",
              world().size(), kSteps / 2, largest_position_difference(uninterrupted, on_one), world().size(),
              largest_position_difference(uninterrupted, on_ranks), roundoff);
  EXPECT_LE(largest_position_difference(uninterrupted, on_one), 10.0 * roundoff);
  EXPECT_LE(largest_position_difference(uninterrupted, on_ranks), 10.0 * roundoff);
  EXPECT_NEAR(on_one.energy.kinetic(), uninterrupted.energy.kinetic(),
              10.0 * std::abs(perturbed.energy.kinetic() - one.energy.kinetic()) + 1e-12);
  // ctest keeps the 4-rank run's file for the runs on other rank counts (below)
  if (const char* keep = std::getenv("FDCOSIM_TEST_STATE_DIR"); keep != nullptr && world().size() == 4)
    std::filesystem::copy_file(path, std::filesystem::path(keep) / "state_saved_on_4_ranks.h5",
                               std::filesystem::copy_options::overwrite_existing);
  std::remove(path.c_str());
}

// The state the 4-rank run saved (ctest runs that one first) continues on
// this run's rank count as the run not interrupted did, to the same bound.
TEST(Decomposition, StateSavedOnFourRanksRestartsOnTheseRanks) {
  const char* dir = std::getenv("FDCOSIM_TEST_STATE_DIR");
  if (dir == nullptr) GTEST_SKIP() << "run by ctest, after the 4-rank run that saves the state";
  const std::filesystem::path path = std::filesystem::path(dir) / "state_saved_on_4_ranks.h5";
  auto restarted = make_bed(1, true);
  // collective: rank 0 gets here after it saved the file (the test above)
  restarted->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  int saved = world().rank() == 0 && std::filesystem::exists(path) ? 1 : 0;
  world().broadcast(&saved, sizeof saved, 0);  // every rank fails alike, none waits for another
  ASSERT_TRUE(saved) << path << ": the 4-rank run (dem_mpi.test_decomposition.ranks4) saves it";
  load_state(*restarted, path);
  restarted->run(kSteps - kSteps / 2);
  const Summary on_these = summarise(*restarted);
  if (world().rank() != 0) return;
  const Summary one = run_alone(1), perturbed = run_alone(1, true);
  const double difference = largest_position_difference(one, on_these);
  std::printf("ranks %d: the state saved on 4 ranks, continued here: %.3e radii from one rank's run (1 ulp: %.3e)\n",
              world().size(), difference, largest_position_difference(one, perturbed));
  ASSERT_EQ(on_these.grains.size(), one.grains.size());
  EXPECT_LE(difference, 10.0 * largest_position_difference(one, perturbed));
}

TEST(Decomposition, OneRankUnderMpiIsThePlainRunBitForBit) {
  // With one rank there are no ghosts and no migrants: the distributed code
  // path must then change nothing, not even the last bit.
  if (world().size() != 1) GTEST_SKIP() << "one rank only";
  auto sim = make_bed(1, true);
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  sim->run(300);
  auto alone = make_bed(1, true);
  alone->run(300);
  const Summary a = summarise(*sim), b = summarise(*alone);
  EXPECT_EQ(largest_position_difference(a, b), 0.0);
  EXPECT_EQ(a.floor, b.floor);
  EXPECT_EQ(a.energy.kinetic(), b.energy.kinetic());
}

TEST(Decomposition, EveryRankStopsWithTheSameReasonWhenOneGrainBlowsUp) {
  // A grain made non-finite on the last rank: every rank must throw at the
  // same step with that rank's message, none left waiting in a collective.
  auto sim = make_bed(1, false);
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper));
  sim->run(10);
  if (world().rank() == world().size() - 1 && sim->n_owned() > 0)
    sim->particles().velocity[0] = Vec3(std::nan(""), 0.0, 0.0);
  try {
    sim->run(5);
    FAIL() << "the run went on with a non-finite grain";
  } catch (const CollectiveError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    EXPECT_EQ(sim->step_index(), 10) << "every rank stops in the step that found it";
  }
}

TEST(Decomposition, RebalancesWhenTheGrainsCrowdIntoOnePart) {
  // All grains in the left third of the box: the cuts follow the count.
  if (world().size() == 1) GTEST_SKIP() << "one rank has nothing to balance";
  auto sim = make_bed(1, false);
  ParticleStore& p = sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i) p.position[i].x() = kLower.x() + p.position[i].x() / 3.0;
  sim->particles_changed();
  DecompositionSettings slabs;
  slabs.ranks_per_axis = {world().size(), 1, 1};
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper, slabs));
  sim->run(1);
  // the cuts were placed by count at distribution: one grain layer's
  // granularity (16 grains per x row of a 128-grain layer) allows ~10 %
  EXPECT_LT(sim->decomposition()->imbalance(), 1.0 + 0.1 * world().size());
}

TEST(Decomposition, RebalancesAsTheGrainsDriftIntoOnePart) {
  // Every grain thrown towards the low-x wall at 3 m/s: the slabs of the
  // high x empty during the run, and the cuts must follow (at a rebuild
  // whose busiest rank holds more than 1.05 times the mean).
  if (world().size() == 1) GTEST_SKIP() << "one rank has nothing to balance";
  auto sim = make_bed(1, false);
  for (auto& v : sim->particles().velocity) v.x() -= 3.0;
  DecompositionSettings slabs;
  slabs.ranks_per_axis = {world().size(), 1, 1};
  sim->distribute(std::make_unique<DomainDecomposition>(world(), kLower, kUpper, slabs));
  sim->run(3 * kSteps);  // 0.06 s: the bed drifts half the box's length
  const DomainDecomposition& d = *sim->decomposition();
  const std::uint64_t grains = sim->n_particles_total();
  if (world().rank() == 0)
    std::printf("ranks %d: %llu rebalances, imbalance %.3f after the last rebuild, %llu grains\n", world().size(),
                static_cast<unsigned long long>(d.traffic().rebalances), d.imbalance(),
                static_cast<unsigned long long>(grains));
  EXPECT_GT(d.traffic().rebalances, 0u);
  EXPECT_EQ(grains, 12u * 8u * 16u) << "no grain lost or doubled by the moving cuts";
  // the cuts divide the count, to a layer's granularity (one grain in 16 of
  // a row between two cuts) and the drift since the rebuild
  EXPECT_LT(d.imbalance(), 1.0 + 0.1 * world().size());
}

TEST(DecompositionGrid, SlabsAlongThePipeForTheBoxAndTwoDirectionsForTheChamber) {
  const double reach = 2 * 0.0125 + 0.00105;  // the paper-resolution grading's 2 r_max + skin
  EXPECT_EQ(DomainDecomposition::grid_for(Vec3(3.8, 0.5, 0.5), 4, reach, {0, 0, 0}), (std::array<int, 3>{4, 1, 1}));
  // 64 slabs would cut 63 x 0.25 = 15.75 m²; 16 x 2 x 2 cuts 15 x 0.25 + 2 x 3.8 x 0.5 = 7.55 m², the least
  EXPECT_EQ(DomainDecomposition::grid_for(Vec3(3.8, 0.5, 0.5), 64, reach, {0, 0, 0}), (std::array<int, 3>{16, 2, 2}));
  const auto chamber = DomainDecomposition::grid_for(Vec3(3.8, 2.5, 1.3), 512, reach, {0, 0, 0});
  EXPECT_EQ(chamber[0] * chamber[1] * chamber[2], 512);
  EXPECT_GT(chamber[1], 1) << "a 3.8 x 2.5 m chamber on 512 ranks is cut in a second direction";
  EXPECT_THROW(DomainDecomposition::grid_for(Vec3(0.1, 0.1, 0.1), 64, reach, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(DomainDecomposition::grid_for(Vec3(1, 1, 1), 4, reach, {3, 1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace fdcosim::dem

int main(int argc, char** argv) {
  fdcosim::dem::MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (fdcosim::dem::Communicator::world().rank() != 0) {
    // one rank reports; a failure on another still fails the job (its exit code)
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}
