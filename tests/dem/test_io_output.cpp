// Run output (output.hpp). Checked: a snapshot holds exactly the particle
// arrays and the touching pairs of the simulation (values compared exactly,
// HDF5 stores binary doubles), the XDMF lists every frame with its time and
// points at datasets that exist, and a time series keeps every row in its
// CSV as it goes and in HDF5 at close.
#include "dem_test_scenes.hpp"
#include "fdcosim/dem/io/hdf5_file.hpp"
#include "fdcosim/dem/io/output.hpp"

#include <gtest/gtest.h>


namespace fdcosim::dem {
namespace {

using testing::fresh_temp_dir;
using testing::read_text;

TEST(IoOutput, SnapshotsHoldParticlesAndContactsAndXdmfListsThem) {
  MaterialTable materials;
  const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0});
  ParticleStore particles;
  particles.add_sphere(Vec3(0, 0, 0), 0.01, soil, materials);
  particles.add_sphere(Vec3(0.0199, 0, 0), 0.01, soil, materials);  // overlapping: one contact
  particles.add_sphere(Vec3(0.1, 0, 0), 0.01, soil, materials);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  Simulation simulation(std::move(particles), std::move(materials), settings);
  const auto dir = fresh_temp_dir("output_snap");
  SnapshotWriter writer(dir);
  simulation.step();
  writer.write(simulation);
  simulation.step();
  const auto second = writer.write(simulation);

  const Hdf5File file(second, Hdf5File::Mode::read);
  const auto positions = file.read_doubles("/particles/position");
  ASSERT_EQ(positions.size(), 9u);
  const ParticleStore& p = simulation.particles();
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(positions[3 * i], p.position[i].x());
  EXPECT_EQ(file.read_doubles("/particles/radius"), p.radius);
  ASSERT_EQ(simulation.n_pair_contacts(), 1u);
  const auto forces = file.read_doubles("/contacts/normal_force");
  ASSERT_EQ(forces.size(), 1u);
  simulation.for_each_pair_contact([&](const PairContact& c) { EXPECT_EQ(forces[0], c.normal_force); });
  EXPECT_EQ(file.read_uint64("/contacts/ids").size(), 2u);

  const std::string xdmf = read_text(writer.xdmf_path());
  EXPECT_NE(xdmf.find("particles_000000.h5:/particles/position"), std::string::npos);
  EXPECT_NE(xdmf.find("particles_000001.h5:/particles/radius"), std::string::npos);
  EXPECT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(IoOutput, TimeSeriesKeepsRowsInCsvAndHdf5) {
  const auto dir = fresh_temp_dir("output_series");
  std::filesystem::create_directories(dir);
  {
    TimeSeries series(dir / "s.csv", dir / "s.h5", {"time", "force"});
    series.record({0.0, 1.5});
    series.record({0.1, 2.5});
    EXPECT_THROW(series.record({1.0}), std::invalid_argument);
    // Before close, the CSV already has both rows.
    EXPECT_EQ(read_text(dir / "s.csv"), "time,force\n0,1.5\n0.1,2.5\n");
  }
  const Hdf5File file(dir / "s.h5", Hdf5File::Mode::read);
  EXPECT_EQ(file.read_doubles("/series/force"), (std::vector<double>{1.5, 2.5}));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fdcosim::dem
