#include <fdcosim/dem/engine/contact_law.hpp>
#include <fdcosim/dem/engine/material.hpp>
#include <fdcosim/dem/engine/planar_wall.hpp>

#include "prefetch.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

/// Candidates between the prefetch of a candidate's data and its use.
constexpr std::size_t kPrefetchDistance = 8;

}  // namespace

PlanarWall::PlanarWall(std::string name, const Vec3& point, const Vec3& normal,
                       std::uint16_t material)
    : name_(std::move(name)), point_(point), point_at_rebuild_(point), material_(material) {
  const double length = normal.norm();
  if (!(length > 0.0)) throw std::invalid_argument("PlanarWall '" + name_ + "': zero normal");
  normal_ = normal / length;
}

void PlanarWall::make_flexible(std::array<double, 2> lower, std::array<double, 2> upper, double spacing) {
  int axis = -1;
  for (int a = 0; a < 3; ++a)
    if (std::abs(normal_[a]) == 1.0) axis = a;
  if (axis < 0) throw std::invalid_argument("PlanarWall '" + name_ + "': only an axis-aligned wall can be flexible");
  in_plane_axes_ = axis == 0 ? std::array<int, 2>{1, 2} : axis == 1 ? std::array<int, 2>{0, 2} : std::array<int, 2>{0, 1};
  membrane_.emplace(lower, upper, spacing);
}

void PlanarWall::set_opening(const Vec3& centre, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("PlanarWall '" + name_ + "': an opening needs a radius > 0");
  if (membrane_) throw std::invalid_argument("PlanarWall '" + name_ + "': a flexible wall cannot have an opening");
  const Vec3 offset = centre - point_;
  opening_offset_ = offset - offset.dot(normal_) * normal_;
  opening_radius_ = radius;
}

double PlanarWall::displacement_since_rebuild() const {
  const double plane_shift = (point_ - point_at_rebuild_).dot(normal_);
  return membrane_ ? membrane_->max_node_motion(plane_shift) : std::abs(plane_shift);
}

// Candidates: particles whose surface is within the skin of the plane. The
// history of the previous candidates is renumbered and carried over.
void PlanarWall::on_rebuild(const RebuildContext& context) {
  previous_slots_.clear();
  previous_history_.clear();
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    // a slot past the old order's end: the particles were replaced (a state read)
    if (!history_[k].active() || candidates_[k] >= context.new_slot_of_old.size()) continue;
    const std::uint32_t slot = context.new_slot_of_old[candidates_[k]];
    if (slot == kRemovedSlot) continue;
    previous_slots_.push_back(slot);
    previous_history_.push_back(history_[k]);
  }
  if (context.arrived != nullptr)  // grains that came from another rank with their contacts
    for (const auto& entry : *context.arrived) {
      previous_slots_.push_back(entry.slot);
      previous_history_.push_back(entry.history);
    }
  candidates_.clear();
  const ParticleStore& p = context.particles;
  // A membrane reaches at most its largest offset into the packing.
  const double reach = context.skin + (membrane_ ? std::max(0.0, membrane_->max_offset()) : 0.0);
  for (std::size_t i = 0; i < context.owned(); ++i)
    if ((p.position[i] - point_).dot(normal_) < p.radius[i] + reach)
      candidates_.push_back(static_cast<std::uint32_t>(i));
  history_.assign(candidates_.size(), ContactHistory{});
  for (std::size_t k = 0; k < previous_slots_.size(); ++k) {
    auto it = std::lower_bound(candidates_.begin(), candidates_.end(), previous_slots_[k]);
    if (it != candidates_.end() && *it == previous_slots_[k])
      history_[static_cast<std::size_t>(it - candidates_.begin())] = previous_history_[k];
  }
  point_at_rebuild_ = point_;
  if (membrane_) membrane_->mark_rebuild();
}

void PlanarWall::collect_history(std::vector<BoundaryHistoryEntry>& out) const {
  for (std::size_t k = 0; k < candidates_.size(); ++k)
    if (history_[k].active()) out.push_back({candidates_[k], 0, history_[k], normal_});
}

void PlanarWall::pack_sums(std::vector<double>& values) const {
  values.insert(values.end(), {force_.x(), force_.y(), force_.z(), static_cast<double>(n_contacts_),
                               contact_normal_speed_sum_});
  if (membrane_) membrane_->pack_loads(values);
}

void PlanarWall::unpack_sums(const double*& cursor) {
  force_ = Vec3(cursor[0], cursor[1], cursor[2]);
  n_contacts_ = static_cast<std::size_t>(cursor[3] + 0.5);
  contact_normal_speed_sum_ = cursor[4];
  cursor += 5;
  if (membrane_) membrane_->unpack_loads(cursor);
}

void PlanarWall::add_contact_forces(ParticleStore& particles, const StepContext& context) {
  const MaterialTable& materials = *context.materials;
  const bool rolling = materials.any_rolling(), twisting = materials.any_twisting();
  if (rolling && twisting)
    add_forces_kernel<true, true>(particles, context);
  else if (rolling)
    add_forces_kernel<true, false>(particles, context);
  else if (twisting)
    add_forces_kernel<false, true>(particles, context);
  else
    add_forces_kernel<false, false>(particles, context);
}

template <bool Rolling, bool Twisting>
void PlanarWall::add_forces_kernel(ParticleStore& particles, const StepContext& context) {
  const MaterialTable& materials = *context.materials;
  const double wall_young = materials.material(material_).young_modulus;
  force_.setZero();
  n_contacts_ = 0;
  contact_normal_speed_sum_ = 0.0;
  if (membrane_) membrane_->clear_loads();
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    const std::uint32_t i = candidates_[k];
    // The candidates are scattered over the particle arrays (a floor touches
    // one particle per column of the packing) and no longer in the cache
    // after the pair loop: ask for the data of the candidate
    // kPrefetchDistance places on, so that the misses overlap instead of
    // stalling the loop one by one.
    if (k + kPrefetchDistance < candidates_.size()) {
      const std::uint32_t ahead = candidates_[k + kPrefetchDistance];
      prefetch(&particles.position[ahead]);
      prefetch(&particles.velocity[ahead]);
      prefetch(&particles.angular_velocity[ahead]);
      prefetch(&particles.force[ahead]);
      prefetch(&particles.torque[ahead]);
      prefetch(&particles.radius[ahead]);
      prefetch(&particles.material[ahead]);
      prefetch(&history_[k + kPrefetchDistance]);
    }
    const double r = particles.radius[i];
    // A flexible wall: the surface lies h(x) further in, and moves at the
    // plane's velocity plus the nodes' speed along the normal.
    WallMembrane::Weights weights;
    double offset = 0.0;
    Vec3 surface_velocity = velocity_;
    if (membrane_) {
      const Vec3& x = particles.position[i];
      weights = membrane_->weights(x[in_plane_axes_[0]], x[in_plane_axes_[1]]);
      offset = membrane_->offset_at(weights);
      surface_velocity += membrane_->speed_at(weights) * normal_;
    }
    double distance = (particles.position[i] - point_).dot(normal_) - offset;
    Vec3 contact_normal = normal_;
    bool at_rim = false;
    if (opening_radius_ > 0.0) {
      // The foot of the centre in the opening: the nearest solid point is on
      // the rim (a centre on the axis touches nothing).
      const Vec3 from_centre = particles.position[i] - point_ - opening_offset_;
      const Vec3 in_plane = from_centre - from_centre.dot(normal_) * normal_;
      const double rho = in_plane.norm();
      if (rho < opening_radius_) {
        at_rim = true;
        const Vec3 to_centre = rho > 0.0 ? Vec3(from_centre - (opening_radius_ / rho) * in_plane) : Vec3(r * normal_);
        distance = rho > 0.0 ? to_centre.norm() : 2.0 * r;
        contact_normal = to_centre / to_centre.norm();
      }
    }
    ContactHistory& h = history_[k];
    const double overlap = r - distance;  // eq. 1 with the wall as body 1
    const PairProperties& pair = materials.pair(particles.material[i], material_);
    auto stiffness_of_pair = [&]() {
      return sphere_boundary_stiffness(pair, materials.material(particles.material[i]).young_modulus,
                                       r, wall_young);
    };
    auto kinematics = [&]() {
      return sphere_boundary_kinematics(contact_normal, contact_normal, overlap, r, particles.velocity[i],
                                        particles.angular_velocity[i], surface_velocity, Vec3::Zero(),
                                        context.dt);
    };
    if (overlap <= 0.0) {
      if (h.active()) {  // separated: the history ends
        if (context.energy != nullptr) {
          const ContactResponse released = release_on_separation(kinematics(), stiffness_of_pair(), h);
          context.energy->friction_dissipated += released.friction_dissipation;
          context.energy->rolling_dissipated += released.rolling_dissipation;
        }
        h = ContactHistory{};
      }
      continue;
    }
    if (distance < 0.0 && !at_rim) {
      ++n_tunnelled_;
      if (!tunnel_reported_) {
        std::ostringstream first;
        first << "particle " << particles.id[i] << " is behind wall '" << name_ << "' (centre " << -distance
              << " m past the plane) at step " << context.step;
        first_tunnelling_ = first.str();
        std::cerr << "fdcosim-dem: warning: " << first_tunnelling_
                  << "; the step is too large or the wall moves too fast\n";
        tunnel_reported_ = true;
      }
    }
    ++n_contacts_;
    const ContactStiffness stiffness = stiffness_of_pair();
    const ContactKinematics kin = kinematics();
    const ContactResponse response = evaluate_contact<Rolling, Twisting>(kin, stiffness, h);
    const double arm = r - 0.5 * overlap;
    particles.force[i] -= response.force_on_1;
    particles.torque[i] += arm * contact_normal.cross(response.force_on_1) + response.couple_on_2;
    force_ += response.force_on_1;
    const double normal_speed = particles.velocity[i].dot(normal_);
    contact_normal_speed_sum_ += normal_speed;
    if (membrane_) {
      membrane_->deposit(weights, -response.force_on_1.dot(normal_), stiffness.normal, normal_speed);
    }
    if (context.energy != nullptr) {
      const ContactElasticEnergy held = contact_elastic_energy(stiffness, overlap, h);
      EnergyLedger& e = *context.energy;
      e.elastic_normal += held.normal;
      e.elastic_tangential += held.tangential;
      e.elastic_rolling += held.rolling + held.twisting;
      e.friction_dissipated += response.friction_dissipation;
      e.rolling_dissipated += response.rolling_dissipation;
      // work of the wall's motion on the particle
      e.boundary_work += context.dt * (-response.force_on_1).dot(surface_velocity);
    }
  }
}

void PlanarWall::advance(const ParticleStore& /*particles*/, const StepContext& context) {
  point_ += context.dt * velocity_;
  if (membrane_) point_ += membrane_->advance(context.dt) * normal_;  // the plane keeps the mean
}

std::size_t PlanarWall::memory_bytes() const {
  return candidates_.capacity() * sizeof(std::uint32_t) +
         history_.capacity() * sizeof(ContactHistory) +
         previous_slots_.capacity() * sizeof(std::uint32_t) +
         previous_history_.capacity() * sizeof(ContactHistory);
}

}  // namespace fdcosim::dem
