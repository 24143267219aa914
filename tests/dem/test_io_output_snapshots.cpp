// Snapshots for the soil figures of the pull-out (output.hpp,
// snapshot_schedule.hpp; paper Figures 15 and 16). Checked:
// - the contact network of a snapshot is the simulation's: as many rows as
//   touching pairs, and the Polyline connectivity (/contacts/slots) joins the
//   two spheres of each contact, whose centre distance in the same file is the
//   sum of the radii minus the contact's overlap (tolerance: round-off of a
//   norm, 1e-12 of the radius), with ids matching the slots;
// - /particles/displacement is the position minus the position at the first
//   snapshot of the same particle id, exactly (the same subtraction), also
//   after the neighbour search has re-sorted the slots;
// - the XDMF gives each frame a "contacts" Polyline grid over the particle
//   positions;
// - the schedule: first step, pull start, each listed leading-end
//   displacement once, and the leading end is the mean of the largest-x ring.
#include "dem_test_scenes.hpp"
#include "fdcosim/dem/io/hdf5_file.hpp"
#include "fdcosim/dem/io/output.hpp"
#include "fdcosim/dem/scenes/snapshot_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace fdcosim::dem {
namespace {

using testing::fresh_temp_dir;
using testing::read_text;

Vec3 row(const std::vector<double>& flat, std::size_t i) { return Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]); }

// A 3×3×3 lattice of overlapping grains, added against the cell order (x
// descending) so that the neighbour search re-sorts the slots; released
// without gravity, it springs apart and the contacts change.
Simulation overlapping_lattice() {
  MaterialTable materials;
  const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0});
  ParticleStore particles;
  for (int i = 2; i >= 0; --i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        particles.add_sphere(Vec3(0.0195 * i, 0.0195 * j, 0.0195 * k), 0.01 + 0.0002 * (i + j + k), soil, materials);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  return Simulation(std::move(particles), std::move(materials), settings);
}

TEST(IoOutputSnapshots, ContactNetworkJoinsTheTwoSpheresOfEachContact) {
  Simulation simulation = overlapping_lattice();
  const auto dir = fresh_temp_dir("snapshots_network");
  SnapshotWriter writer(dir);
  simulation.step();
  const auto path = writer.write(simulation, {"first_step", 0.0});

  const Hdf5File file(path, Hdf5File::Mode::read);
  const auto positions = file.read_doubles("/particles/position");
  const auto radii = file.read_doubles("/particles/radius");
  const auto ids = file.read_uint64("/particles/id");
  const auto slots = file.read_uint64("/contacts/slots");
  const auto pair_ids = file.read_uint64("/contacts/ids");
  const auto overlaps = file.read_doubles("/contacts/overlap");
  const auto normal_forces = file.read_doubles("/contacts/normal_force");
  const auto shear_magnitudes = file.read_doubles("/contacts/shear_force_magnitude");
  const std::size_t n_contacts = simulation.n_pair_contacts();
  ASSERT_GT(n_contacts, 26u);  // at least the lattice bonds of a 3×3×3 block are touching
  ASSERT_EQ(slots.size(), 2 * n_contacts);
  ASSERT_EQ(overlaps.size(), n_contacts);
  ASSERT_EQ(normal_forces.size(), n_contacts);
  ASSERT_EQ(shear_magnitudes.size(), n_contacts);
  for (std::size_t c = 0; c < n_contacts; ++c) {
    const std::size_t a = slots[2 * c], b = slots[2 * c + 1];
    ASSERT_LT(a, radii.size());
    ASSERT_LT(b, radii.size());
    const double distance = (row(positions, a) - row(positions, b)).norm();
    EXPECT_NEAR(distance, radii[a] + radii[b] - overlaps[c], 1e-12 * radii[a]) << "contact " << c;
    EXPECT_GT(overlaps[c], 0.0);
    EXPECT_EQ(pair_ids[2 * c], ids[a]);
    EXPECT_EQ(pair_ids[2 * c + 1], ids[b]);
  }
  std::size_t c = 0;
  simulation.for_each_pair_contact([&](const PairContact& contact) {
    EXPECT_EQ(normal_forces[c], contact.normal_force);
    EXPECT_EQ(shear_magnitudes[c], contact.shear_force.norm());
    ++c;
  });
  EXPECT_EQ(file.attribute_text("/particles", "reason"), "first_step");
  EXPECT_EQ(file.attribute_double("/particles", "leading_end_displacement"), 0.0);

  const std::string xdmf = read_text(writer.xdmf_path());
  EXPECT_NE(xdmf.find("TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" +
                            std::to_string(n_contacts) + "\""),
            std::string::npos);
  EXPECT_NE(xdmf.find("particles_000000.h5:/contacts/slots"), std::string::npos);
  EXPECT_NE(xdmf.find("particles_000000.h5:/particles/displacement"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(IoOutputSnapshots, DisplacementIsPositionMinusFirstPositionById) {
  Simulation simulation = overlapping_lattice();
  const auto dir = fresh_temp_dir("snapshots_displacement");
  SnapshotWriter writer(dir);
  simulation.step();
  const auto first_path = writer.write(simulation);
  for (int n = 0; n < 200; ++n) simulation.step();
  const auto second_path = writer.write(simulation);
  ASSERT_GT(simulation.n_rebuilds(), 1);

  const Hdf5File first(first_path, Hdf5File::Mode::read);
  const Hdf5File second(second_path, Hdf5File::Mode::read);
  EXPECT_EQ(first.read_doubles("/particles/displacement"), std::vector<double>(3 * 27, 0.0));
  std::map<std::uint64_t, Vec3> first_position;
  const auto first_ids = first.read_uint64("/particles/id");
  const auto first_positions = first.read_doubles("/particles/position");
  for (std::size_t i = 0; i < first_ids.size(); ++i) first_position[first_ids[i]] = row(first_positions, i);
  const auto ids = second.read_uint64("/particles/id");
  const auto positions = second.read_doubles("/particles/position");
  const auto displacements = second.read_doubles("/particles/displacement");
  ASSERT_EQ(displacements.size(), positions.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const Vec3 expected = row(positions, i) - first_position.at(ids[i]);
    EXPECT_EQ(row(displacements, i), expected) << "particle id " << ids[i];
    largest = std::max(largest, expected.norm());
  }
  EXPECT_GT(largest, 1e-5);  // the lattice did spring apart: the check is not of zeros
  std::filesystem::remove_all(dir);
}

TEST(SnapshotSchedule, FirstStepPullStartAndEachListedDisplacementOnce) {
  SnapshotSchedule schedule({0.014, 0.002, 0.003});
  EXPECT_EQ(schedule.after_step(0.0), "first_step");
  EXPECT_EQ(schedule.after_step(0.0), "");
  EXPECT_EQ(schedule.after_step(1e-9), "");  // round-off of a prescribed zero is not a pull
  EXPECT_EQ(schedule.after_step(1e-6), "pull_start");
  EXPECT_EQ(schedule.after_step(0.0019), "");
  EXPECT_EQ(schedule.after_step(0.0035), "displacement 0.002 m, displacement 0.003 m");
  EXPECT_EQ(schedule.after_step(0.0036), "");
  EXPECT_EQ(schedule.after_step(0.014), "displacement 0.014 m");
  EXPECT_EQ(schedule.after_step(0.02), "");
}

TEST(SnapshotSchedule, LeadingEndIsTheMeanOfTheLargestXRing) {
  // Two rings of three vertices, at x = 0 and x = 1 (the pulled end).
  const std::vector<double> reference = {0, 1, 0, 0, 0, 1, 0, -1, 0, 1, 1, 0, 1, 0, 1, 1, -1, 0};
  const LeadingEnd leading_end(reference);
  EXPECT_EQ(leading_end.n_ring_vertices(), 3u);
  std::vector<double> moved = reference;
  moved[0] += 0.5;  // the far ring moves: not the leading end
  moved[9] += 0.001;
  moved[12] += 0.002;
  moved[15] += 0.003;
  EXPECT_NEAR(leading_end.displacement(moved.data()), 0.002, 1e-15);
}

}  // namespace
}  // namespace fdcosim::dem
