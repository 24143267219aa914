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
//   of the sand. Rings of one zone scatter by about 0.01; where two
//   gradings far apart meet, the ring across the boundary packs denser
//   (0.025 for sizes 2 apart, 0.05 for the cases' 2.7), so a transition ring
//   of the grading halfway between separates them (ShellZone), and the
//   rings across both its boundaries are checked;
// - the radial stress carries across the boundary: σ_rr, the normal traction
//   on the cylindrical boundary, is continuous in a bed at rest
//   (equilibrium); on rings one coarse grain wide the boundary ring carries
//   its neighbours' mean within 25 % (a gap would carry none, a locked-in
//   dense layer about twice as much);
// - the keys that make no sense are refused, naming the key and the limit.
#include "fdcosim/dem/engine/radial_profile.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <unistd.h>

namespace fdcosim::dem {
namespace {

constexpr double pi = 3.14159265358979323846;

// The zoned bed: a pipe of radius 20 mm in a 0.2 m square box, a 25 mm
// shell; BULK and SHELL are the two sieve curves.
std::string zoned_case(const std::string& bulk, const std::string& shell, const std::string& shell_keys = "") {
  return R"(
[case]
name = "zoned"
participants = ["dem"]
[dem]
scene = "deposition"
threads = 2
[dem.soil]
psd = )" + bulk + R"(
[dem.box]
size = [0.10, 0.20, 0.20]
surcharge = 5.6e3
[dem.pipe]
radius = 0.02
centre = [0.10, 0.10]
n_around = 24
n_along = 6
[dem.shell]
thickness = 0.025
)" + shell_keys + R"(psd = )" + shell + R"(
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
}

// Two zoned beds: one of sizes 2 apart (5 and 10 mm, narrow curves), and one
// at the cases' ratio of 2.7 with their curves' shapes (the paper-resolution
// grading in the shell, the quick case's beyond, both scaled by 0.4).
struct ZonedBed {
  std::string text;
  double fine_d50, coarse_d50;          // m
  double fine_min, fine_max, coarse_min, coarse_max;  // m, the curves' ends
};
const ZonedBed kTwoToOne{zoned_case("[[0.009, 0.0], [0.011, 100.0]]", "[[0.0045, 0.0], [0.0055, 100.0]]"), 0.005,
                         0.010, 0.0045, 0.0055, 0.009, 0.011};
const ZonedBed kCasesRatio{
    zoned_case("[[0.0120, 0.0], [0.0144, 30.0], [0.016, 50.0], [0.0184, 85.0], [0.0208, 100.0]]",
               "[[0.0042, 0.0], [0.006, 50.0], [0.0068, 65.0], [0.008, 85.0], [0.010, 100.0]]"),
    0.006, 0.016, 0.0042, 0.010, 0.012, 0.0208};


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
  // The transition ring counts: 0.08 m of shell and 0.03 m of ring reach the floor.
  const std::string ring = message_of("[dem.shell]\nthickness = 0.08\ntransition = 0.03\n");
  EXPECT_NE(ring.find("dem.shell.thickness"), std::string::npos) << ring;
  EXPECT_NE(ring.find("transition"), std::string::npos) << ring;
  const std::string negative = message_of("[dem.shell]\nthickness = 0.05\ntransition = -0.01\n");
  EXPECT_NE(negative.find("dem.shell.transition"), std::string::npos) << negative;
  const std::string coarse = message_of("[dem.shell]\nthickness = 0.05\npsd = [[0.01, 0.0], [0.005, 100.0]]\n");
  EXPECT_NE(coarse.find("dem.shell.psd"), std::string::npos) << coarse;
  const std::string imported = message_of("[dem.packing]\nfile = \"p.csv\"\n[dem.shell]\nthickness = 0.05\n");
  EXPECT_NE(imported.find("imports one"), std::string::npos) << imported;
}

void expect_no_gap_and_no_layer(const ZonedBed& bed) {
  const SceneSettings s = read_scene_settings(casefile::CaseFile::parse(bed.text, "zoned.toml"));
  ASSERT_TRUE(s.shell.has_value());
  const auto out = std::filesystem::temp_directory_path() / ("fdcosim_test_zoned_" + std::to_string(::getpid()));
  SceneModel model = generate_scene_packing(s, out, [](const std::string& line) { std::cout << line << "\n"; });
  std::filesystem::remove_all(out);
  const Simulation& simulation = *model.simulation;
  const double boundary = s.pipe_radius + s.shell->thickness;  // 0.045 m
  const double coarse_d = bed.coarse_d50, fine_d = bed.fine_d50;
  const auto bins = radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], s.pipe_radius, 0.095, 0.005,
                                   s.box.lower[0], s.box.upper[0]);
  for (const RadialBin& b : bins) {
    std::cout << "ring " << b.inner * 1e3 << "-" << b.outer * 1e3 << " mm: porosity " << b.porosity << ", "
              << b.grains << " grains of mean d " << b.mean_diameter * 1e3 << " mm, sigma_rr " << b.radial_stress
              << " Pa, sigma_zz " << b.vertical_stress << " Pa, p " << b.mean_stress << " Pa, " << b.contacts
              << " contacts\n";
  }
  auto ring_at = [&](double r) -> const RadialBin& {
    for (const RadialBin& b : bins)
      if (r >= b.inner && r < b.outer) return b;
    throw std::logic_error("no ring");
  };
  // The grains of each zone are where they belong: the rings well inside the
  // shell hold the fine grading, those well outside it the coarse.
  const std::vector<double> shell_rings{0.0325, 0.0375}, bulk_rings{0.0725, 0.0775, 0.0825, 0.0875};
  for (double r : shell_rings) {
    EXPECT_GT(ring_at(r).mean_diameter, bed.fine_min) << "ring at " << r << " m";
    EXPECT_LT(ring_at(r).mean_diameter, bed.fine_max) << "ring at " << r << " m";
  }
  for (double r : bulk_rings) {
    EXPECT_GT(ring_at(r).mean_diameter, bed.coarse_min) << "ring at " << r << " m";
    EXPECT_LT(ring_at(r).mean_diameter, bed.coarse_max) << "ring at " << r << " m";
  }
  // The zones' own porosity: away from the pipe's wall layer (two fine
  // diameters), from the boundary (a coarse radius either side, where the
  // zones blend) and from the box's walls.
  auto mean_of = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / double(v.size());
  };
  std::vector<double> shell_porosity, bulk_porosity;
  for (double r : shell_rings) shell_porosity.push_back(ring_at(r).porosity);
  for (double r : bulk_rings) bulk_porosity.push_back(ring_at(r).porosity);
  const double zone_porosity = 0.5 * (mean_of(shell_porosity) + mean_of(bulk_porosity));
  // The boundary ring is one coarse diameter wide, the finest on which a
  // porosity is a property of the packing rather than of single grains.
  // Both boundaries: the shell's and, beyond the transition ring, the bulk's.
  for (const double at : {boundary, boundary + s.shell->transition}) {
    const auto across = radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], at - 0.5 * coarse_d,
                                       at + 0.5 * coarse_d, coarse_d, s.box.lower[0], s.box.upper[0]);
    std::cout << "zones " << mean_of(shell_porosity) << " (shell), " << mean_of(bulk_porosity)
              << " (bulk); the ring across " << at * 1e3 << " mm " << across.front().porosity << "\n";
    EXPECT_NEAR(across.front().porosity, zone_porosity, 0.03) << "the ring across " << at << " m";
  }
  for (const RadialBin& b : bins) {
    if (b.inner >= s.pipe_radius + 2.0 * fine_d) {
      EXPECT_LT(b.porosity, 0.48) << "a gap at " << b.inner << " m";
    }
  }
  // σ_rr across the boundary, on rings one coarse diameter wide (the finest
  // on which a contact stress is a continuum stress): the ring centred on
  // the boundary against the mean of the rings either side, within 25 %. A
  // gap would unload the boundary ring (σ_rr near 0) and a locked-in dense
  // layer would carry about twice its neighbours' stress.
  // (The inner ring starts a fine diameter off the pipe: the pipe's own
  // contacts are not grain pairs, so its wall layer's stress is not counted.)
  auto ring = [&](double inner, double outer) {
    return radial_profile(simulation, s.pipe_centre[0], s.pipe_centre[1], inner, outer, outer - inner,
                          s.box.lower[0], s.box.upper[0])
        .front();
  };
  const std::vector<RadialBin> rings{ring(s.pipe_radius + fine_d, boundary - 0.5 * coarse_d),
                                     ring(boundary - 0.5 * coarse_d, boundary + 0.5 * coarse_d),
                                     ring(boundary + 0.5 * coarse_d, boundary + 1.5 * coarse_d)};
  for (const RadialBin& b : rings)
    std::cout << "ring " << b.inner * 1e3 << "-" << b.outer * 1e3 << " mm: sigma_rr " << b.radial_stress << " Pa\n";
  const double neighbours = 0.5 * (rings[0].radial_stress + rings[2].radial_stress);
  EXPECT_NEAR(rings[1].radial_stress, neighbours, 0.25 * neighbours);
}

TEST(PackingZoned, ShellMeetsTheBulkWithoutAGapOrALayer) { expect_no_gap_and_no_layer(kTwoToOne); }

// At the cases' size ratio (2.7) one boundary between the two gradings
// packed into a layer 0.05 denser than the zones (0.362 against 0.392 and
// 0.429); the transition ring of half a bulk grain at the halfway grading,
// the default, brings the rings across both boundaries to 0.390 and 0.388
// (packing seeds 1 and 2) against zones of 0.411 and 0.412.
TEST(PackingZoned, AtTheCasesSizeRatioTheShellMeetsTheBulkWithoutALayer) { expect_no_gap_and_no_layer(kCasesRatio); }

}  // namespace
}  // namespace fdcosim::dem
