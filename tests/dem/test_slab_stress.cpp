// The soil stress per slab along the box (slab_stress.hpp) and its summary
// at the report's two moments (soil_stress_summary.hpp): hand-made contact
// lists against sigma = sum f l / V, and a row of grains pressed together,
// whose contact forces are F_N = K_N delta of the linear law (eq. 2-4).
#include <fdcosim/dem/io/hdf5_file.hpp>
#include <fdcosim/dem/engine/slab_stress.hpp>
#include <fdcosim/dem/scenes/soil_stress_summary.hpp>

#include "dem_test_scenes.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <fstream>

namespace fdcosim::dem {
namespace {

using testing::kPi;

TEST(SlabStress, HandMadeContactsGiveTheirSumOverTheSlabVolume) {
  // Box x in [0, 1] m, 0.5 x 0.4 m section, a pipe of 0.1 m radius: each of
  // the 4 slabs holds (0.25 m) x (0.2 - pi 0.01) m^2 of soil. A contact on
  // an inner edge (x = 0.25) belongs to the slab above it; one at the box's
  // end (x = 1) to none. Round-off of a few sums: 1e-12.
  const Vec3 lower(0.0, 0.0, 0.0), upper(1.0, 0.5, 0.4);
  const std::vector<ContactStressTerm> contacts{{0.10, Vec3(1.0, 2.0, 3.0)},
                                                {0.25, Vec3(10.0, 0.0, -4.0)},
                                                {0.60, Vec3(5.0, 6.0, 7.0)},
                                                {0.70, Vec3(-1.0, 1.0, 2.0)},
                                                {1.00, Vec3(100.0, 100.0, 100.0)}};
  const SlabStresses s = slab_stresses(contacts, lower, upper, 0.1, 4);
  const double volume = 0.25 * (0.5 * 0.4 - kPi * 0.01);
  const std::vector<Vec3> expected{Vec3(1.0, 2.0, 3.0), Vec3(10.0, 0.0, -4.0), Vec3(4.0, 7.0, 9.0), Vec3::Zero()};
  ASSERT_EQ(s.x_centre.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(s.x_centre[k], 0.125 + 0.25 * double(k), 1e-15);
    EXPECT_NEAR(s.xx[k], expected[k].x() / volume, 1e-12 * 100.0 / volume);
    EXPECT_NEAR(s.yy[k], expected[k].y() / volume, 1e-12 * 100.0 / volume);
    EXPECT_NEAR(s.zz[k], expected[k].z() / volume, 1e-12 * 100.0 / volume);
  }
  EXPECT_THROW(slab_stresses(contacts, lower, upper, 1.0, 4), std::invalid_argument);  // pipe wider than the box
  EXPECT_THROW(slab_stresses(contacts, lower, upper, 0.1, 0), std::invalid_argument);
}

// A row of four 10 mm grains along x at y = z = 0.05, each `overlap` into
// the next, no gravity, and a step of 1 ns: in it the 150 N contact forces
// move the 11 g grains by F / m dt^2 ~ 1e-14 m, 1e-10 of the overlap.
Simulation pressed_row(double overlap) {
  MaterialTable materials = testing::soil_and_wall(PairProperties{}, PairProperties{});
  ParticleStore p;
  const double r = 0.01;
  for (int k = 0; k < 4; ++k) p.add_sphere(Vec3(0.05 + k * (2.0 * r - overlap), 0.05, 0.05), r, 0, materials);
  SimulationSettings settings;
  settings.threads = 1;
  settings.integrator.gravity = Vec3::Zero();
  settings.timestep = 1e-9;
  return Simulation(std::move(p), std::move(materials), settings);
}

TEST(SlabStress, ARowOfPressedGrainsCarriesItsContactForcesAlongX) {
  // Each contact: F_N = K_N delta with K_N = (2 E r)/2 = E r (eq. 3-4), the
  // branch 2 r - delta along x, no shear in the first step: f l =
  // (E r delta (2 r - delta), 0, 0), to the 1e-10 the step moved the
  // grains (1e-9); the centres and the extent to 1e-12 m.
  const double r = 0.01, delta = 1e-4, young = 150e6;
  Simulation sim = pressed_row(delta);
  sim.step();
  const SoilContactState state = soil_contact_state(sim);
  ASSERT_EQ(state.contacts.size(), 3u);
  const double fl = young * r * delta * (2.0 * r - delta);
  std::vector<double> centres;
  for (const ContactStressTerm& c : state.contacts) {
    EXPECT_NEAR(c.force_times_branch.x() / fl, 1.0, 1e-9);
    EXPECT_NEAR(c.force_times_branch.y(), 0.0, 1e-12 * fl);
    EXPECT_NEAR(c.force_times_branch.z(), 0.0, 1e-12 * fl);
    centres.push_back(c.centre_x);
  }
  std::sort(centres.begin(), centres.end());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(centres[k], 0.05 + (k + 0.5) * (2.0 * r - delta), 1e-12);
  EXPECT_NEAR(state.lower.x(), 0.05 - r, 1e-12);
  EXPECT_NEAR(state.upper.x(), 0.05 + 3.0 * (2.0 * r - delta) + r, 1e-12);
  EXPECT_NEAR(state.lower.y(), 0.05 - r, 1e-12);
  EXPECT_NEAR(state.upper.z(), 0.05 + r, 1e-12);
  // Three slabs of the row's length, one contact in each: sigma_xx =
  // f l / (slab length x (2 r)^2), sigma_yy = sigma_zz = 0.
  const SlabStresses s = slab_stresses(state.contacts, state.lower, state.upper, 0.0, 3);
  const double slab_volume = (state.upper.x() - state.lower.x()) / 3.0 * (state.upper.y() - state.lower.y()) *
                             (state.upper.z() - state.lower.z());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.xx[k] / (fl / slab_volume), 1.0, 1e-9);
    EXPECT_NEAR(s.yy[k], 0.0, 1e-9 * s.xx[k]);
  }
}

TEST(SoilStressSummary, KeepsThePullStartAndTheStateNearestFourteenMillimetres) {
  // The moments the report drew: the first "pull_start" and the first of
  // the snapshots nearest 14 mm; both in the slabs of the latter's box.
  Simulation sim = pressed_row(1e-4);
  sim.step();
  SoilStressSummary summary(0.0);
  summary.observe(sim, "first_step", 0.0);
  summary.observe(sim, "pull_start", 2e-7);
  summary.observe(sim, "displacement 0.002 m", 0.002);
  summary.observe(sim, "end", 0.003);
  summary.observe(sim, "end again", 0.003);  // as near, later: not taken
  const auto dir = testing::fresh_temp_dir("soil_stress_summary");
  std::filesystem::create_directories(dir);
  { Hdf5File create(dir / "dem_interface.h5", Hdf5File::Mode::create); }
  summary.write(dir / "dem_summary.json", dir / "dem_interface.h5");
  std::ifstream in(dir / "dem_summary.json");
  const nlohmann::json json = nlohmann::json::parse(in).at("stress_along_box");
  EXPECT_EQ(json.at("pulled_reason").get<std::string>(), "end");
  EXPECT_EQ(json.at("pulled_leading_end_displacement_m").get<double>(), 0.003);
  const SoilContactState state = soil_contact_state(sim);
  const SlabStresses expected = slab_stresses(state.contacts, state.lower, state.upper, 0.0, SoilStressSummary::n_slabs);
  const Hdf5File h5(dir / "dem_interface.h5", Hdf5File::Mode::read);
  for (const char* moment : {"pulled", "before_pull"}) {
    EXPECT_EQ(json.at(moment).at("xx").get<std::vector<double>>(), expected.xx) << moment;
    EXPECT_EQ(json.at(moment).at("zz").get<std::vector<double>>(), expected.zz) << moment;
    EXPECT_EQ(h5.read_doubles(std::string("/summary/stress_along_box/") + moment + "/xx"), expected.xx) << moment;
  }
  EXPECT_NEAR(json.at("box_section_m2").get<double>(), 0.02 * 0.02, 1e-10);
  std::filesystem::remove_all(dir);
}

TEST(SoilStressSummary, InterfaceRadiusIsTheRingsDistanceFromItsAxis) {
  // 16 vertices on a circle of 57.15 mm about (0.15, 0.15), at two x.
  std::vector<double> coordinates;
  for (const double x : {0.0, 0.6})
    for (int k = 0; k < 16; ++k)
      coordinates.insert(coordinates.end(), {x, 0.15 + 0.05715 * std::cos(2 * kPi * k / 16),
                                             0.15 + 0.05715 * std::sin(2 * kPi * k / 16)});
  EXPECT_NEAR(interface_radius(coordinates), 0.05715, 1e-15);
  EXPECT_THROW(interface_radius({1.0, 2.0}), std::invalid_argument);
}

}  // namespace
}  // namespace fdcosim::dem
