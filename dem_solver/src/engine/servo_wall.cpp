#include "fdcosim/dem/engine/servo_wall.hpp"

#include "fdcosim/dem/engine/contact_law.hpp"
#include "fdcosim/dem/engine/material.hpp"

#include <algorithm>
#include <stdexcept>

namespace fdcosim::dem {

ServoWall::ServoWall(std::string name, const Vec3& point, const Vec3& normal,
                     std::uint16_t material, double area, const StressServoSettings& settings)
    : PlanarWall(std::move(name), point, normal, material),
      settings_(settings),
      wall_material_(material),
      area_(area) {
  if (!(area > 0.0)) throw std::invalid_argument("servo wall: area must be > 0");
  if (!(settings.gain > 0.0 && settings.gain <= 1.0)) {
    throw std::invalid_argument("servo wall: gain must be in (0, 1] (servo_control.hpp)");
  }
}

void ServoWall::control_stress(const StressServoSettings& settings) {
  settings_ = settings;
  mode_ = Mode::stress;
}

void ServoWall::drive(double speed) {
  mode_ = Mode::speed;
  set_velocity(speed * normal());
}

void ServoWall::restore(Mode mode, double speed, const StressServoSettings& settings) {
  mode_ = mode;
  settings_ = settings;
  set_velocity(speed * normal());
}

void ServoWall::on_rebuild(const RebuildContext& context) {
  PlanarWall::on_rebuild(context);
  contact_stiffness_ = 0.0;  // radii may have changed (growth)
}

double ServoWall::mean_contact_stiffness(const ParticleStore& particles,
                                         const MaterialTable& materials) {
  if (contact_stiffness_ > 0.0 || particles.empty()) return contact_stiffness_;
  const double wall_young = materials.material(wall_material_).young_modulus;
  double sum = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const PairProperties& pair = materials.pair(particles.material[i], wall_material_);
    sum += sphere_boundary_stiffness(pair, materials.material(particles.material[i]).young_modulus,
                                     particles.radius[i], wall_young)
               .normal;
  }
  contact_stiffness_ = sum / static_cast<double>(particles.size());
  return contact_stiffness_;
}

void ServoWall::advance(const ParticleStore& particles, const StepContext& context) {
  PlanarWall::advance(particles, context);
  WallMembrane* nodes = membrane();
  if (mode_ != Mode::stress) {
    if (nodes != nullptr) nodes->set_speeds_to_zero();  // driven: the membrane moves as one plate
    return;
  }
  if (nodes != nullptr) {
    // Each node holds the target stress over the area its hat function
    // carries, with the same Newton step as the plate (servo_control.hpp).
    // Its stiffness Σ w K_N bounds the force a unit node motion meets
    // (Σ w² K_N) plus what its neighbours feel (Σ w w' K_N), so all nodes
    // stepping at once still never overshoot (Gershgorin: the row sums of the
    // node stiffness matrix are these stiffnesses).
    // A node also follows the particles it touches (their mean speed along
    // the normal): under a soil heaving at speed v, the correction alone
    // lags by v k dt / gain (in the quick pull-out case the top stress rose
    // to 6.3 kPa at 0.075 m/s and to 5.9 kPa at half that speed, which made
    // the peak force depend on the pull speed).
    set_velocity(Vec3::Zero());
    for (std::size_t k = 0; k < nodes->n_nodes(); ++k) {
      const double correction = servo_wall_speed(settings_, nodes->node_force(k), area_ * nodes->area_fraction(k),
                                                 nodes->node_stiffness(k), context.dt);
      nodes->set_speed(k, std::clamp(nodes->contact_speed(k) + correction, -settings_.max_speed, settings_.max_speed));
    }
    return;
  }
  const double k_wall =
      static_cast<double>(n_contacts()) * mean_contact_stiffness(particles, *context.materials);
  const double correction = servo_wall_speed(settings_, normal_force(), area_, k_wall, context.dt);
  const double speed = settings_.follow_contacts ? std::clamp(mean_contact_normal_speed() + correction,
                                                              -settings_.max_speed, settings_.max_speed)
                                                 : correction;
  set_velocity(speed * normal());
}

}  // namespace fdcosim::dem
