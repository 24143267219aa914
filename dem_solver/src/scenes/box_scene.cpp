#include "fdcosim/dem/scenes/box_scene.hpp"

#include "fdcosim/dem/engine/communicator.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace fdcosim::dem {

BoxScene::BoxScene(Simulation& simulation, const BoxSceneSettings& settings)
    : initial_box_(settings.box) {
  const Box& b = settings.box;
  const Vec3 lower(b.lower[0], b.lower[1], b.lower[2]);
  const Vec3 upper(b.upper[0], b.upper[1], b.upper[2]);
  const std::uint16_t m = settings.wall_material;
  auto add = [&](const char* name, const Vec3& point, const Vec3& normal) {
    return static_cast<PlanarWall*>(
        &simulation.add_boundary(std::make_unique<PlanarWall>(name, point, normal, m)));
  };
  walls_[0] = add("bottom", lower, Vec3::UnitZ());
  // A servo wall held in place (speed 0) until hold_side_stresses() or hold_front_stress().
  auto add_servo = [&](const char* name, const Vec3& point, const Vec3& normal, double area) {
    auto* wall = static_cast<ServoWall*>(&simulation.add_boundary(
        std::make_unique<ServoWall>(name, point, normal, m, area, settings.side_servo)));
    wall->drive(0.0);
    return wall;
  };
  side_servo_ = settings.side_servo;
  walls_[1] = add("x_min", lower, Vec3::UnitX());
  if (settings.stress_controlled_front) {
    servo_front_ = add_servo("x_max", upper, -Vec3::UnitX(), (b.upper[1] - b.lower[1]) * (b.upper[2] - b.lower[2]));
    walls_[2] = servo_front_;
  } else {
    walls_[2] = add("x_max", upper, -Vec3::UnitX());
  }
  if (settings.stress_controlled_sides) {
    const double area = (b.upper[0] - b.lower[0]) * (b.upper[2] - b.lower[2]);
    servo_sides_ = {add_servo("y_min", lower, Vec3::UnitY(), area), add_servo("y_max", upper, -Vec3::UnitY(), area)};
    walls_[3] = servo_sides_[0];
    walls_[4] = servo_sides_[1];
  } else {
    walls_[3] = add("y_min", lower, Vec3::UnitY());
    walls_[4] = add("y_max", upper, -Vec3::UnitY());
  }
  if (settings.servo_top) {
    const double area = (b.upper[0] - b.lower[0]) * (b.upper[1] - b.lower[1]);
    servo_ = static_cast<ServoWall*>(&simulation.add_boundary(
        std::make_unique<ServoWall>("top", upper, -Vec3::UnitZ(), m, area, *settings.servo_top)));
    top_ = servo_;
    if (settings.top_node_spacing > 0.0) {
      servo_->make_flexible({b.lower[0], b.lower[1]}, {b.upper[0], b.upper[1]}, settings.top_node_spacing);
    }
  } else {
    if (settings.top_node_spacing > 0.0) throw std::invalid_argument("box: a flexible top wall needs the servo");
    top_ = add("top", upper, -Vec3::UnitZ());
  }
  if (settings.pipe) {
    const PipeSurfaceSettings& p = *settings.pipe;
    pipe_region_ = p.region;
    pipe_ = static_cast<TriangleSurface*>(&simulation.add_boundary(std::make_unique<TriangleSurface>(
        make_cylinder_surface("pipe", p.region.start, p.region.axis, p.region.length,
                              p.region.radius, p.n_around, p.n_along, p.material))));
    pipe_->set_vertical_freedom(p.vertical_freedom);
  }
}

double BoxScene::side_area() const {
  const Box b = box();  // its height follows the top wall
  return (b.upper[0] - b.lower[0]) * (b.upper[2] - b.lower[2]);
}

double BoxScene::end_area() const {
  const Box b = box();
  return (b.upper[1] - b.lower[1]) * (b.upper[2] - b.lower[2]);
}

double BoxScene::hold_stress(ServoWall& wall, double area) {
  wall.set_area(area);  // the stress it holds is the one side_stresses() / front_stress() report
  StressServoSettings held = side_servo_;
  held.target_stress = wall.normal_force() / area;
  // The pull drags the soil against the wall at up to the pull's speed: the
  // wall moves with the grains it touches, and the correction holds the
  // stress (a plain correction lagged to three times the held stress at the
  // front of the paper-resolution case).
  held.follow_contacts = true;
  wall.control_stress(held);
  return held.target_stress;
}

std::array<double, 2> BoxScene::hold_side_stresses() {
  if (servo_sides_[0] == nullptr) throw std::logic_error("hold_side_stresses: the side walls are not servo walls");
  return {hold_stress(*servo_sides_[0], side_area()), hold_stress(*servo_sides_[1], side_area())};
}

double BoxScene::hold_front_stress() {
  if (servo_front_ == nullptr) throw std::logic_error("hold_front_stress: the front wall is not a servo wall");
  return hold_stress(*servo_front_, end_area());
}

std::array<double, 2> BoxScene::side_stresses() const {
  const double area = side_area();
  return {walls_[3]->normal_force() / area, walls_[4]->normal_force() / area};
}

double BoxScene::front_stress() const { return walls_[2]->normal_force() / end_area(); }

Box BoxScene::box() const {
  Box b = initial_box_;
  b.upper[2] = top_->point().z();
  return b;
}

double BoxScene::container_volume() const { return dem::container_volume(box(), pipe_region_); }

double BoxScene::porosity(const Simulation& simulation) const {
  double solid = 0.0;  // own grains (all when not distributed), summed over the ranks
  const std::vector<double>& radius = simulation.particles().radius;
  for (std::size_t i = 0; i < simulation.n_owned(); ++i) solid += 4.0 / 3.0 * 3.14159265358979323846 * radius[i] * radius[i] * radius[i];
  if (simulation.distributed()) solid = Communicator::world().sum(solid);
  return 1.0 - solid / container_volume();
}

double BoxScene::top_stress() const {
  const Box b = box();
  return top_->normal_force() / ((b.upper[0] - b.lower[0]) * (b.upper[1] - b.lower[1]));
}

double BoxScene::bottom_stress() const {
  const Box b = box();
  return walls_[0]->normal_force() / ((b.upper[0] - b.lower[0]) * (b.upper[1] - b.lower[1]));
}

void add_packing(ParticleStore& particles, const Packing& packing, std::uint16_t material,
                 const MaterialTable& materials) {
  particles.reserve(particles.size() + packing.size());
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const auto& p = packing.positions[i];
    particles.add_sphere(Vec3(p[0], p[1], p[2]), packing.radii[i], material, materials);
  }
}

Packing packing_of(const ParticleStore& particles, const std::optional<Box>& box) {
  // In the order of the particles' ids (the order they were added), not of
  // their current slots, which the spatial sorting changes.
  std::vector<std::size_t> slot_of_rank(particles.size());
  for (std::size_t i = 0; i < slot_of_rank.size(); ++i) slot_of_rank[i] = i;
  std::sort(slot_of_rank.begin(), slot_of_rank.end(),
            [&](std::size_t a, std::size_t b) { return particles.id[a] < particles.id[b]; });
  Packing packing;
  packing.box = box;
  packing.positions.reserve(particles.size());
  packing.radii.reserve(particles.size());
  for (std::size_t slot : slot_of_rank) {
    const Vec3& x = particles.position[slot];
    packing.add({x[0], x[1], x[2]}, particles.radius[slot]);
  }
  return packing;
}

}  // namespace fdcosim::dem
