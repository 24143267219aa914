// A zoned packing (packing.hpp ShellZone, [dem.shell]): fine grains in a
// shell around the pipe, coarse grains beyond it.
// Physics checked:
// - the radial profile's porosity quadrature: a sphere cut in half by a bin
//   boundary gives half its volume to each side, one inside a bin all of it
//   (round-off);
// - the packing made by the scene has the fine grains inside the shell and
//   the coarse ones outside, and no gap and no denser or looser layer where
//   they meet: the porosity of the ring one coarse diameter wide across the
//   boundary stays within 0.03 of the zones' own. The tolerance is a quarter
//   of the span between the random close (0.36) and random loose (0.44 to
//   0.48) packings of spheres: a layer outside it would be a different state
//   of the sand. Rings of one zone scatter by about 0.01; a boundary drawn
//   sharply by the grains' centres left the ring 0.035 denser, the blended
//   one (packing.cpp) about 0.025;
// - the radial stress carries across the boundary: σ_rr, the normal traction
//   on the cylindrical boundary, is continuous in a bed at rest
//   (equilibrium); on rings one coarse grain wide the boundary ring carries
//   its neighbours' mean within 25 % (a gap would carry none, a locked-in
//   dense layer about twice as much);
// - the keys that make no sense are refused, naming the key and the limit.
#include "fdcosim/dem/radial_profile.hpp"
#include "fdcosim/dem/scenes.hpp"
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

namespace fdcosim::dem {
namespace {

constexpr double pi = 3.14159265358979323846;

const char* kZonedCase = R"(
[case]
name = "zoned"
participants = ["dem"]
[dem]
scene = "deposition"
threads = 2
[dem.soil]
psd = [[0.009, 0.0], [0.011, 100.0]]
[dem.box]
size = [0.05, 0.16, 0.16]      # 5 coarse grains long: about 3 300 grains
surcharge = 5.6e3
[dem.pipe]
radius = 0.02
centre = [0.08, 0.08]
n_around = 24
n_along = 6
[dem.shell]
thickness = 0.025
psd = [[0.0045, 0.0], [0.0055, 100.0]]
[dem.packing]
porosity = 0.44              # dense; this small box takes many rounds to 0.43
deposition_friction_angle = 6.0
friction_reduction = 0.4
stage_unbalanced_threshold = 0.05
min_settle_time = 0.003
max_settle_time = 0.015
growth_time = 0.005
[dem.output]
snapshots = false
)";

Simulation single_sphere(const Vec3& centre, double radius) {
  MaterialTable materials;
  const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0});
  ParticleStore particles;
  particles.add_sphere(centre, radius, soil, materials);
  SimulationSettings settings;
  settings.threads = 1;
  return Simulation(std::move(particles), std::move(materials), settings);
}

TEST(PackingZoned, RadialProfileSplitsASphereByVolume) {
  const double r = 0.004;
  // Centre on a ring boundary far from the axis (the boundary is then a
  // plane across the sphere, and the lattice of points is symmetric about it).
  Simulation split = single_sphere(Vec3(0.5, 1.0, 0.0), r);
  const auto halves = radial_profile(split, 0.0, 0.0, 0.99, 1.01, 0.01, 0.0, 1.0);
  const double volume = 4.0 / 3.0 * pi * r * r * r;
  const auto solid = [&](const RadialBin& b) {
    return (1.0 - b.porosity) * pi * (b.outer * b.outer - b.inner * b.inner) * 1.0;
  };
  ASSERT_EQ(halves.size(), 2u);
  EXPECT_NEAR(solid(halves[0]), 0.5 * volume, 1e-9 * volume);
  EXPECT_NEAR(solid(halves[1]), 0.5 * volume, 1e-9 * volume);
  Simulation inside = single_sphere(Vec3(0.5, 1.005, 0.0), r);
  const auto whole = radial_profile(inside, 0.0, 0.0, 0.99, 1.02, 0.01, 0.0, 1.0);
  EXPECT_NEAR(solid(whole[1]), volume, 1e-9 * volume);
  EXPECT_EQ(whole[1].grains, 1u);
}

TEST(PackingZoned, ShellKeysAreCheckedAgainstThePipeAndTheBox) {
  const auto message_of = [](const std::string& text) {
    return testing::scene_settings_error(
        "[dem]\nscene = \"deposition\"\n[dem.box]\nsize = [0.5, 0.4, 0.4]\n[dem.pipe]\nradius = 0.05\n"
        "centre = [0.2, 0.15]\n" + text);
  };
  // The axis is 0.15 m from the floor: a shell may be at most 0.1 m thick.
  const std::string thick = message_of("[dem.shell]\nthickness = 0.12\n");
  EXPECT_NE(thick.find("dem.shell.thickness"), std::string::npos) << thick;
  EXPECT_NE(thick.find("below 0.1 m"), std::string::npos) << thick;
  EXPECT_EQ(message_of("[dem.shell]\nthickness = 0.08\n"), "");
  const std::string coarse = message_of("[dem.shell]\nthickness = 0.05\npsd = [[0.01, 0.0], [0.005, 100.0]]\n");
  EXPECT_NE(coarse.find("dem.shell.psd"), std::string::npos) << coarse;
  const std::string imported = message_of("[dem.packing]\nfile = \"p.csv\"\n[dem.shell]\nthickness = 0.05\n");
  EXPECT_NE(imported.find("imports one"), std::string::npos) << imported;
}

TEST(PackingZoned, ShellMeetsTheBulkWithoutAGapOrALayer) {
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(kZonedCase, "zoned.toml"));
  ASSERT_TRUE(s.shell.has_value());
  const auto out = std::filesystem::temp_directory_path() / ("fdcosim_test_zoned_" + std::to_string(::getpid()));
  SceneModel model = generate_scene_packing(s, out, [](const std::string& line) { std::cout << line << "\n"; });
  std::filesystem::remove_all(out);
  const Simulation& simulation = *model.simulation;
  const double boundary = s.pipe_radius + s.shell->thickness;  // 0.045 m
  const auto bins = radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], s.pipe_radius, 0.075, 0.005,
                                   s.box.lower[0], s.box.upper[0]);
  for (const RadialBin& b : bins) {
    std::cout << "ring " << b.inner * 1e3 << "-" << b.outer * 1e3 << " mm: porosity " << b.porosity << ", "
              << b.grains << " grains of mean d " << b.mean_diameter * 1e3 << " mm, sigma_rr " << b.radial_stress
              << " Pa, sigma_zz " << b.vertical_stress << " Pa, p " << b.mean_stress << " Pa, " << b.contacts
              << " contacts\n";
  }
  // The grains of each zone are where they belong: the rings well inside the
  // shell hold the fine grading (4.5-5.5 mm), those well outside the coarse.
  auto ring_at = [&](double r) -> const RadialBin& {
    for (const RadialBin& b : bins)
      if (r >= b.inner && r < b.outer) return b;
    throw std::logic_error("no ring");
  };
  for (double r : {0.0325, 0.0375}) {
    EXPECT_GT(ring_at(r).mean_diameter, 0.0045);
    EXPECT_LT(ring_at(r).mean_diameter, 0.0055);
  }
  for (double r : {0.0625, 0.0675}) {
    EXPECT_GT(ring_at(r).mean_diameter, 0.009);
    EXPECT_LT(ring_at(r).mean_diameter, 0.011);
  }
  // The zones' own porosity and ring-to-ring scatter: away from the pipe's
  // wall layer (a fine diameter and more) and from the boundary (a coarse
  // diameter either side).
  auto mean_of = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / double(v.size());
  };
  const std::vector<double> shell_porosity{ring_at(0.0325).porosity, ring_at(0.0375).porosity};
  const std::vector<double> bulk_porosity{ring_at(0.0575).porosity, ring_at(0.0625).porosity,
                                          ring_at(0.0675).porosity};
  const double zone_porosity = 0.5 * (mean_of(shell_porosity) + mean_of(bulk_porosity));
  // The boundary ring is one coarse diameter wide, the finest on which a
  // porosity is a property of the packing rather than of single grains.
  const auto across = radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], boundary - 0.005,
                                     boundary + 0.005, 0.01, s.box.lower[0], s.box.upper[0]);
  std::cout << "zones " << mean_of(shell_porosity) << " (shell), " << mean_of(bulk_porosity)
            << " (bulk); boundary ring " << across.front().porosity << "\n";
  EXPECT_NEAR(across.front().porosity, zone_porosity, 0.03);
  for (const RadialBin& b : bins) {
    if (b.inner >= s.pipe_radius + 0.005) {
      EXPECT_LT(b.porosity, 0.48) << "a gap at " << b.inner << " m";
    }
  }
  // σ_rr across the boundary, on rings one coarse diameter wide (the finest
  // on which a contact stress is a continuum stress): the ring centred on
  // the boundary against the mean of the rings either side, within 25 %.
  // The rings of one zone differ by up to 8 % here; a gap would unload the
  // boundary ring (σ_rr near 0) and a locked-in dense layer would carry
  // about twice its neighbours' stress.
  const auto coarse = radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], boundary - 0.015,
                                     boundary + 0.015, 0.01, s.box.lower[0], s.box.upper[0]);
  ASSERT_EQ(coarse.size(), 3u);
  for (const RadialBin& b : coarse)
    std::cout << "ring " << b.inner * 1e3 << "-" << b.outer * 1e3 << " mm: sigma_rr " << b.radial_stress << " Pa\n";
  const double neighbours = 0.5 * (coarse[0].radial_stress + coarse[2].radial_stress);
  EXPECT_NEAR(coarse[1].radial_stress, neighbours, 0.25 * neighbours);
}

}  // namespace
}  // namespace fdcosim::dem
