// Average stress of the soil in slabs along the box (x), from the grain
// contacts: the Love-Weber average over a volume V,
//   sigma_ij = (1 / V) sum_c f_i l_j,
// over the grain-grain contacts c whose branch centre lies in V, with
// f = F_N n + F_T the force on the second grain and l = n (r1 + r2 - overlap)
// the branch vector from the first to the second (the sum of contact_stress
// in packing_generator.cpp); compression positive. V is a slab of the soil:
// the box section less the pipe's, times the slab's length.
//
// Contacts with the walls and the pipe are not counted, so the slab stress
// misses their part: about one grain radius of each wall's branch, a
// fraction r / H of the vertical stress at the floor and the top each.
//
// Why: the box's walls are frictionless, so the front wall (x = x_max) is
// the only support against the soil's axial drag, and the axial stress near
// the front must reach about the pull force over the box section.
#pragma once

#include "fdcosim/dem/engine/particles.hpp"

#include <cstddef>
#include <vector>

namespace fdcosim::dem {

class Simulation;

/// One contact's part of the sum: its branch centre's x and f_i l_i for
/// i = x, y, z (the diagonal of f (x) l).
struct ContactStressTerm {
  double centre_x;
  Vec3 force_times_branch;
};

/// The soil's contacts at this moment and the extent of its grains (centres
/// -+ radius: the walls are where the outermost grains touch them).
struct SoilContactState {
  std::vector<ContactStressTerm> contacts;
  Vec3 lower, upper;
};
SoilContactState soil_contact_state(const Simulation& simulation);

/// sigma_xx, sigma_yy, sigma_zz (Pa) in `n_slabs` equal slabs of
/// [lower.x, upper.x], each of section (upper - lower)_y (upper - lower)_z
/// less pi pipe_radius^2 (the pipe along x through the whole box).
struct SlabStresses {
  std::vector<double> x_centre, xx, yy, zz;
};
SlabStresses slab_stresses(const std::vector<ContactStressTerm>& contacts, const Vec3& lower, const Vec3& upper,
                           double pipe_radius, std::size_t n_slabs = 8);

}  // namespace fdcosim::dem
