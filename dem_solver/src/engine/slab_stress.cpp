#include "fdcosim/dem/engine/slab_stress.hpp"

#include "fdcosim/dem/engine/simulation.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace fdcosim::dem {

SoilContactState soil_contact_state(const Simulation& simulation) {
  const ParticleStore& p = simulation.particles();
  SoilContactState state;
  state.lower = Vec3::Constant(std::numeric_limits<double>::infinity());
  state.upper = -state.lower;
  for (std::size_t i = 0; i < p.size(); ++i) {
    state.lower = state.lower.cwiseMin(p.position[i] - Vec3::Constant(p.radius[i]));
    state.upper = state.upper.cwiseMax(p.position[i] + Vec3::Constant(p.radius[i]));
  }
  simulation.for_each_pair_contact([&](const PairContact& c) {
    const Vec3 branch = c.normal * (p.radius[c.slot1] + p.radius[c.slot2] - c.overlap);
    const Vec3 force = c.normal_force * c.normal + c.shear_force;
    state.contacts.push_back({0.5 * (p.position[c.slot1].x() + p.position[c.slot2].x()), force.cwiseProduct(branch)});
  });
  return state;
}

SlabStresses slab_stresses(const std::vector<ContactStressTerm>& contacts, const Vec3& lower, const Vec3& upper,
                           double pipe_radius, std::size_t n_slabs) {
  constexpr double pi = 3.14159265358979323846;
  const double section = (upper.y() - lower.y()) * (upper.z() - lower.z()) - pi * pipe_radius * pipe_radius;
  if (n_slabs == 0 || !(upper.x() > lower.x()) || !(section > 0.0))
    throw std::invalid_argument("slab_stresses: " + std::to_string(n_slabs) + " slabs of x in [" +
                                std::to_string(lower.x()) + ", " + std::to_string(upper.x()) + "] m, soil section " +
                                std::to_string(section) + " m^2 (expected at least one slab, a box longer than 0 "
                                "and a section larger than the pipe's)");
  // The edges as numpy's linspace puts them (the report's before).
  std::vector<double> edges(n_slabs + 1);
  const double step = (upper.x() - lower.x()) / double(n_slabs);
  for (std::size_t k = 0; k < n_slabs; ++k) edges[k] = lower.x() + double(k) * step;
  edges[n_slabs] = upper.x();
  SlabStresses out;
  for (std::size_t k = 0; k < n_slabs; ++k) {
    Vec3 sum = Vec3::Zero();
    for (const ContactStressTerm& c : contacts)
      if (c.centre_x >= edges[k] && c.centre_x < edges[k + 1]) sum += c.force_times_branch;
    const double volume = (edges[k + 1] - edges[k]) * section;
    out.x_centre.push_back(0.5 * (edges[k] + edges[k + 1]));
    out.xx.push_back(sum.x() / volume);
    out.yy.push_back(sum.y() / volume);
    out.zz.push_back(sum.z() / volume);
  }
  return out;
}

}  // namespace fdcosim::dem
