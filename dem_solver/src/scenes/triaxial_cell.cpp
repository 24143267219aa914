#include "fdcosim/dem/scenes/triaxial_cell.hpp"

#include "fdcosim/dem/engine/contact_law.hpp"
#include "fdcosim/dem/engine/stress_measure.hpp"

#include <algorithm>
#include <memory>

namespace fdcosim::dem {
namespace {

int axis_of(int face) { return face / 2; }
/// Inward normal of a face: +e_axis on the "min" face, −e_axis on the "max" one.
Vec3 inward_normal(int face) {
  Vec3 n = Vec3::Zero();
  n[axis_of(face)] = face % 2 == 0 ? 1.0 : -1.0;
  return n;
}

const char* face_name(int face) {
  static const char* names[] = {"triaxial_x_min", "triaxial_x_max", "triaxial_y_min",
                                "triaxial_y_max", "triaxial_z_min", "triaxial_z_max"};
  return names[face];
}

}  // namespace

TriaxialCell::TriaxialCell(Simulation& simulation, const Vec3& lower, const Vec3& upper,
                           std::uint16_t wall_material)
    : simulation_(simulation), wall_material_(wall_material) {
  for (int face = 0; face < n_faces; ++face) {
    const Vec3 point = face % 2 == 0 ? lower : upper;
    auto wall = std::make_unique<PlanarWall>(face_name(face), point, inward_normal(face), wall_material);
    walls_[face] = wall.get();
    simulation_.add_boundary(std::move(wall));
  }
}

Vec3 TriaxialCell::lower() const {
  return {wall(x_min).point().x(), wall(y_min).point().y(), wall(z_min).point().z()};
}

Vec3 TriaxialCell::upper() const {
  return {wall(x_max).point().x(), wall(y_max).point().y(), wall(z_max).point().z()};
}

double TriaxialCell::volume() const {
  const Vec3 d = dimensions();
  return d.x() * d.y() * d.z();
}

double TriaxialCell::face_area(int face) const {
  const Vec3 d = dimensions();
  return d.prod() / d[axis_of(face)];
}

double TriaxialCell::wall_stress(int face) const { return wall(face).normal_force() / face_area(face); }

Vec3 TriaxialCell::axis_wall_stresses() const {
  Vec3 s;
  for (int axis = 0; axis < 3; ++axis)
    s[axis] = 0.5 * (wall_stress(2 * axis) + wall_stress(2 * axis + 1));
  return s;
}

std::size_t TriaxialCell::n_wall_contacts(int face) const { return wall(face).n_contacts(); }

double TriaxialCell::boundary_speed(int face) const {
  const ParticleStore& particles = simulation_.particles();
  const PlanarWall& w = wall(face);
  double sum = 0.0;
  std::size_t n = 0;
  for (const std::uint32_t slot : w.candidates()) {
    if (slot >= particles.size()) continue;
    if ((particles.position[slot] - w.point()).dot(w.normal()) >= particles.radius[slot]) continue;
    sum += particles.velocity[slot].dot(w.normal());
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

void TriaxialCell::servo(int face, const StressServoSettings& settings, double mean_particle_stiffness,
                         double integral_time, bool follow_boundary) {
  const double dt = simulation_.timestep();
  const double contact_stiffness = static_cast<double>(wall(face).n_contacts()) * mean_particle_stiffness;
  const double proportional =
      servo_wall_speed(settings, wall(face).normal_force(), face_area(face), contact_stiffness, dt);
  double& integral = integral_speed_[face];
  // Without contacts the proportional part is the approach at full speed:
  // nothing to learn from it.
  if (integral_time > 0.0 && wall(face).n_contacts() > 0)
    integral = std::clamp(integral + proportional * dt / integral_time, -settings.max_speed, settings.max_speed);
  const double follow = follow_boundary ? boundary_speed(face) : 0.0;
  const double speed = std::clamp(follow + proportional + integral, -settings.max_speed, settings.max_speed);
  wall(face).set_velocity(speed * inward_normal(face));
}

void TriaxialCell::drive(int face, double speed) {
  integral_speed_[face] = 0.0;
  wall(face).set_velocity(speed * inward_normal(face));
}

TriaxialCell::StressBalance TriaxialCell::stress_balance() const {
  const ParticleStore& particles = simulation_.particles();
  const MaterialTable& materials = simulation_.materials();
  const double dt = simulation_.timestep();
  // The configuration at the start of the last step, where its forces were
  // evaluated (leapfrog: x(t+dt) = x(t) + dt v(t+dt/2); walls: p += dt v_w).
  auto position = [&](std::uint32_t slot) -> Vec3 {
    return particles.position[slot] - dt * particles.velocity[slot];
  };
  std::array<Vec3, n_faces> plane;
  for (int face = 0; face < n_faces; ++face) plane[face] = wall(face).point() - dt * wall(face).velocity();
  const Vec3 lower(plane[x_min].x(), plane[y_min].y(), plane[z_min].z());
  const Vec3 upper(plane[x_max].x(), plane[y_max].y(), plane[z_max].z());
  const Vec3 size = upper - lower;
  const double volume = size.prod();
  const Vec3 centre = 0.5 * (lower + upper);

  AverageStressAccumulator accumulator;
  // Sphere–sphere: force on 2 is F_N n + F_T (contact_law.hpp: force_on_1 =
  // −F_N n − F_T, F_N = K_N Δ, eq. 2–4), branch x2 − x1. The pairs listed
  // are those touching now; a pair that separated during the step is
  // missing, but its force at the start of the step was below K_N times one
  // step's approach, a few 1e-7 m against micrometre overlaps.
  simulation_.for_each_pair_contact([&](const PairContact& c) {
    const Vec3 branch = position(c.slot2) - position(c.slot1);
    const double distance = branch.norm();
    const double overlap = particles.radius[c.slot1] + particles.radius[c.slot2] - distance;
    if (overlap <= 0.0) return;  // touches only after the step: no force in it
    const Vec3 normal = branch / distance;
    const double kn = series_stiffness(
        particle_normal_stiffness(materials.material(particles.material[c.slot1]).young_modulus,
                                  particles.radius[c.slot1]),
        particle_normal_stiffness(materials.material(particles.material[c.slot2]).young_modulus,
                                  particles.radius[c.slot2]));
    accumulator.add_contact(kn * overlap * normal + c.shear_force, branch);
  });
  // Sphere–wall: the particle pushes the wall along −n with F = K_N (r − d)
  // (frictionless walls carry no tangential force); the contact point is the
  // centre's projection on the plane.
  const double wall_young = materials.material(wall_material_).young_modulus;
  StressBalance balance;
  for (int face = 0; face < n_faces; ++face) {
    const Vec3& n = wall(face).normal();
    for (std::uint32_t i = 0; i < particles.size(); ++i) {
      const double r = particles.radius[i];
      const Vec3 x = position(i);
      const double d = (x - plane[face]).dot(n);
      if (d >= r) continue;
      const std::uint16_t m = particles.material[i];
      const double kn = sphere_boundary_stiffness(materials.pair(m, wall_material_),
                                                  materials.material(m).young_modulus, r, wall_young)
                            .normal;
      const double force = kn * (r - d);
      accumulator.add_boundary_contact(-force * n, x, x - d * n);
    }
    balance.wall[face] = wall(face).normal_force() * size[axis_of(face)] / volume;
  }
  balance.contact = accumulator.stress(volume);
  AverageStressAccumulator unbalanced;
  for (std::uint32_t i = 0; i < particles.size(); ++i)
    unbalanced.add_contact(particles.force[i], position(i) - centre);
  balance.unbalanced = unbalanced.stress(volume);
  return balance;
}

}  // namespace fdcosim::dem
