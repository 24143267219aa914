// Small scenes shared by the DEM core tests.
#pragma once

#include <fdcosim/dem/engine/boundary.hpp>
#include <fdcosim/dem/engine/material.hpp>
#include <fdcosim/dem/engine/particles.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>
#include <fdcosim/dem/scenes/box_scenes.hpp>
#include <fdcosim/dem/engine/simulation.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

namespace fdcosim::dem::testing {

inline constexpr double kPi = 3.14159265358979323846;
inline double degrees(double d) { return d * kPi / 180.0; }

/// An empty path in the temporary folder, unique to this process and `name`
/// (removed if a previous run left it).
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("fdcosim_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

/// The message of the CaseError that read_scene_settings throws for a case
/// text, or "" when the text is valid.
inline std::string scene_settings_error(const std::string& text) {
  try {
    read_scene_settings(casefile::CaseFile::parse(text, "m.toml"));
  } catch (const casefile::CaseError& error) {
    return std::string(error.what());
  }
  return std::string();
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Soil (material 0) and wall (material 1) with the paper's Table 2 values.
inline MaterialTable soil_and_wall(const PairProperties& soil_soil, const PairProperties& soil_wall) {
  MaterialTable table;
  const auto soil = table.add({"soil", 150e6, 2720.0}, soil_soil);
  const auto wall = table.add({"wall", 150e6, 2720.0}, soil_wall);
  table.set_pair(soil, soil, soil_soil);
  table.set_pair(soil, wall, soil_wall);
  table.set_pair(wall, wall, soil_wall);
  return table;
}

/// Applies a constant torque to one particle (a test load through the
/// Boundary interface).
class AppliedTorque : public Boundary {
 public:
  AppliedTorque(std::uint32_t particle_id, const Vec3& torque) : id_(particle_id), torque_(torque) {}
  std::string name() const override { return "applied torque"; }
  void on_rebuild(const RebuildContext& c) override {
    for (std::size_t i = 0; i < c.particles.size(); ++i)
      if (c.particles.id[i] == id_) slot_ = i;
  }
  void add_contact_forces(ParticleStore& p, const StepContext&) override { p.torque[slot_] += torque_; }
  Vec3 force() const override { return Vec3::Zero(); }
  std::size_t n_contacts() const override { return 0; }

 private:
  std::uint32_t id_;
  Vec3 torque_;
  std::size_t slot_ = 0;
};

/// The six walls of the box [lower, upper], normals inwards.
inline void add_box_walls(Simulation& sim, const Vec3& lower, const Vec3& upper,
                          std::uint16_t wall_material) {
  for (int a = 0; a < 3; ++a) {
    Vec3 n = Vec3::Zero();
    n[a] = 1.0;
    sim.add_boundary(std::make_unique<PlanarWall>("low", lower, n, wall_material));
    sim.add_boundary(std::make_unique<PlanarWall>("high", upper, -n, wall_material));
  }
}

/// A loose lattice of spheres (radii 7.5 mm ± 30 %, seeded) over the box
/// [0, side]² × [0, height], for depositions.
inline ParticleStore sphere_cloud(const MaterialTable& materials, int nx, int ny, int nz,
                                  double spacing, unsigned seed) {
  ParticleStore p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> radius(0.0075 * 0.7, 0.0075 * 1.3);
  std::uniform_real_distribution<double> jitter(-0.1 * spacing, 0.1 * spacing);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3 c((i + 0.5) * spacing + jitter(rng), (j + 0.5) * spacing + jitter(rng),
                     (k + 0.5) * spacing);
        p.add_sphere(c, radius(rng), 0, materials);
        // random initial velocities (±0.3 m/s) so that the lattice does not fall as one block
        p.velocity.back() = Vec3(jitter(rng), jitter(rng), jitter(rng)) * (0.3 / (0.1 * spacing));
      }
  return p;
}

}  // namespace fdcosim::dem::testing
