#include <fdcosim/dem/scenes/anchor_scene.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>

#include <stdexcept>

namespace fdcosim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::unique_ptr<Simulation> make_anchor_scene(const Packing& packing,
                                              const AnchorSceneOptions& options) {
  if (!packing.box) throw std::invalid_argument("the packing has no '# box ...' line");
  const bool yade = !options.paper_law;
  PairProperties soil_soil;  // paper Table 2
  soil_soil.stiffness_ratio = 0.7;
  soil_soil.friction_angle = 45.0 * kPi / 180.0;
  soil_soil.rolling = true;
  soil_soil.rolling_stiffness = 0.15;
  soil_soil.rolling_limit = 1.0;
  if (yade) {
    soil_soil.rolling_stiffness_form = RollingStiffness::yade;
    soil_soil.rolling_limit_form = RollingLimit::yade;
    soil_soil.twisting = true;  // CohFrictMat defaults: alphaKtw = 2, etaTwist = -1
    soil_soil.twisting_stiffness = 2.0;
    soil_soil.twisting_limit = -1.0;
  }
  PairProperties soil_wall;  // frictionless, no moments (YADE: wall alphaKr = 0)
  soil_wall.stiffness_ratio = 0.7;
  soil_wall.friction_angle = 0.0;
  soil_wall.rolling = false;
  soil_wall.wall_stiffness = yade ? WallStiffness::yade_box : WallStiffness::rigid;

  MaterialTable materials;
  const auto soil = materials.add({"soil", 150e6, 2720.0}, soil_soil);
  const auto wall = materials.add({"wall", 150e6, 2720.0}, soil_wall);
  materials.set_pair(soil, soil, soil_soil);
  materials.set_pair(soil, wall, soil_wall);
  materials.set_pair(wall, wall, soil_wall);

  ParticleStore particles;
  particles.reserve(packing.size());
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const auto& x = packing.positions[i];
    particles.add_sphere(Vec3(x[0], x[1], x[2]), packing.radii[i], soil, materials);
  }
  SimulationSettings settings;
  settings.integrator.gravity = Vec3(0, 0, -9.81);
  settings.integrator.local_damping = 0.2;
  settings.threads = options.threads;
  settings.timestep = 0.5 * p_wave_timestep(particles, materials);  // YADE 0.5 * PWaveTimeStep()
  auto sim = std::make_unique<Simulation>(std::move(particles), std::move(materials), settings);
  const Vec3 lower(packing.box->lower[0], packing.box->lower[1], packing.box->lower[2]);
  const Vec3 upper(packing.box->upper[0], packing.box->upper[1], packing.box->upper[2]);
  const char* names[3][2] = {{"x_min", "x_max"}, {"y_min", "y_max"}, {"z_min", "z_max"}};
  for (int a = 0; a < 3; ++a) {
    Vec3 n = Vec3::Zero();
    n[a] = 1.0;
    sim->add_boundary(std::make_unique<PlanarWall>(names[a][0], lower, n, wall));
    sim->add_boundary(std::make_unique<PlanarWall>(names[a][1], upper, -n, wall));
  }
  return sim;
}

}  // namespace fdcosim::dem
