// The spheres of a DEM scene as a structure of arrays: one contiguous array
// per field, indexed by the particle's current slot. The neighbour search
// re-sorts the slots into cell order at every rebuild (spatial sorting, for
// cache locality and for the thread partition), so a particle's slot changes;
// its `id` (the order in which it was added) does not.
//
// A particle with inverse_mass 0 does not translate (no force, no gravity);
// one with inverse_inertia 0 does not rotate. Tests hold a sphere's rotation
// this way (paper eq. 5 sliding test).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <cstdint>
#include <vector>

namespace fdcosim::dem {

using Vec3 = Eigen::Vector3d;

class MaterialTable;

class ParticleStore {
 public:
  std::size_t size() const { return radius.size(); }
  bool empty() const { return radius.empty(); }

  /// Adds a sphere at rest with mass and inertia from the material's density
  /// (m = 4/3 π r³ ρ, I = 2/5 m r²). Returns its slot (= size() - 1).
  std::size_t add_sphere(const Vec3& centre, double sphere_radius, std::uint16_t material_index,
                         const MaterialTable& materials);

  /// Recomputes mass and inertia of slot i from its radius (e.g. after a
  /// radius expansion).
  void update_mass(std::size_t i, const MaterialTable& materials);

  double mass(std::size_t i) const { return inverse_mass[i] > 0.0 ? 1.0 / inverse_mass[i] : 0.0; }
  double inertia(std::size_t i) const {
    return inverse_inertia[i] > 0.0 ? 1.0 / inverse_inertia[i] : 0.0;
  }

  /// Reserves room for n particles in every array.
  void reserve(std::size_t n);

  /// Moves every array into the order `old_slot_of_new[new] = old` (a
  /// permutation). `scratch` arrays are reused so that no allocation happens
  /// once they have grown.
  void permute(const std::vector<std::uint32_t>& old_slot_of_new);

  /// Bytes of the permutation scratch arrays (memory figure).
  std::size_t scratch_bytes() const {
    return scratch_vec_.capacity() * sizeof(Vec3) + scratch_double_.capacity() * sizeof(double) +
           scratch_u32_.capacity() * 4 + scratch_u16_.capacity() * 2;
  }

  /// Keeps the slots for which keep[slot] is true, in order.
  void compact(const std::vector<char>& keep);

  // Fields, one array each (SI units).
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;          ///< at the half step t - dt/2 (leapfrog)
  std::vector<Vec3> angular_velocity;  ///< at the half step t - dt/2
  std::vector<Vec3> force;             ///< total force of the current step
  std::vector<Vec3> torque;            ///< total torque of the current step
  std::vector<double> radius;
  std::vector<double> inverse_mass;     ///< 0: translation held
  std::vector<double> inverse_inertia;  ///< 0: rotation held
  std::vector<std::uint16_t> material;
  std::vector<std::uint32_t> id;  ///< stable identity (order of addition)

 private:
  std::vector<Vec3> scratch_vec_;
  std::vector<double> scratch_double_;
  std::vector<std::uint32_t> scratch_u32_;
  std::vector<std::uint16_t> scratch_u16_;
};

}  // namespace fdcosim::dem
