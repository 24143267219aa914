#include <fdcosim/dem/engine/material.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::size_t ParticleStore::add_sphere(const Vec3& centre, double sphere_radius,
                                      std::uint16_t material_index,
                                      const MaterialTable& materials) {
  if (!(sphere_radius > 0.0) || !std::isfinite(sphere_radius))
    throw std::invalid_argument("ParticleStore::add_sphere: radius must be > 0");
  if (material_index >= materials.size())
    throw std::invalid_argument("ParticleStore::add_sphere: no such material");
  position.push_back(centre);
  velocity.push_back(Vec3::Zero());
  angular_velocity.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(sphere_radius);
  inverse_mass.push_back(0.0);
  inverse_inertia.push_back(0.0);
  material.push_back(material_index);
  id.push_back(static_cast<std::uint32_t>(id.size()));
  update_mass(size() - 1, materials);
  return size() - 1;
}

void ParticleStore::update_mass(std::size_t i, const MaterialTable& materials) {
  const double r = radius[i];
  const double m = 4.0 / 3.0 * kPi * r * r * r * materials.material(material[i]).density;
  inverse_mass[i] = 1.0 / m;
  inverse_inertia[i] = 1.0 / (0.4 * m * r * r);
}

void ParticleStore::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  radius.reserve(n);
  inverse_mass.reserve(n);
  inverse_inertia.reserve(n);
  material.reserve(n);
  id.reserve(n);
}

namespace {
template <class T>
void apply_permutation(std::vector<T>& field, const std::vector<std::uint32_t>& old_of_new,
                       std::vector<T>& scratch) {
  scratch.resize(old_of_new.size());
  for (std::size_t k = 0; k < old_of_new.size(); ++k) scratch[k] = field[old_of_new[k]];
  field.swap(scratch);
}
}  // namespace

void ParticleStore::permute(const std::vector<std::uint32_t>& old_slot_of_new) {
  apply_permutation(position, old_slot_of_new, scratch_vec_);
  apply_permutation(velocity, old_slot_of_new, scratch_vec_);
  apply_permutation(angular_velocity, old_slot_of_new, scratch_vec_);
  apply_permutation(force, old_slot_of_new, scratch_vec_);
  apply_permutation(torque, old_slot_of_new, scratch_vec_);
  apply_permutation(radius, old_slot_of_new, scratch_double_);
  apply_permutation(inverse_mass, old_slot_of_new, scratch_double_);
  apply_permutation(inverse_inertia, old_slot_of_new, scratch_double_);
  apply_permutation(material, old_slot_of_new, scratch_u16_);
  apply_permutation(id, old_slot_of_new, scratch_u32_);
}

void ParticleStore::compact(const std::vector<char>& keep) {
  std::vector<std::uint32_t> kept;
  kept.reserve(size());
  for (std::size_t i = 0; i < size(); ++i)
    if (keep[i]) kept.push_back(static_cast<std::uint32_t>(i));
  permute(kept);
}

}  // namespace fdcosim::dem
