#include "fdcosim/dem/engine/triangle_surface.hpp"

#include <sstream>

#include "fdcosim/dem/engine/material.hpp"
#include "fdcosim/dem/engine/triangle_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

constexpr std::size_t kMaxTunnelEventsKept = 100;
// The grid never has more cells than this many per triangle (plus a floor),
// so a large surface with small particles cannot exhaust memory.
constexpr std::size_t kMaxCellsPerTriangle = 64;
constexpr std::size_t kMinCellBudget = 1u << 16;
// Below this many items a loop runs on one thread: waking the team costs
// more than the work (and a lot more on a loaded machine).
constexpr std::size_t kMinParallelItems = 512;

}  // namespace

TriangleSurface::TriangleSurface(std::string name, std::size_t n_vertices,
                                 std::vector<Triangle> triangles, std::uint16_t material)
    : name_(std::move(name)),
      material_(material),
      triangles_(std::move(triangles)),
      positions_(n_vertices, Vec3::Zero()),
      velocities_(n_vertices, Vec3::Zero()),
      vertex_forces_(n_vertices, Vec3::Zero()),
      vertex_stiffness_(n_vertices, 0.0) {
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (std::uint32_t v : triangles_[t]) {
      if (v >= n_vertices) {
        throw std::invalid_argument("surface " + name_ + ": triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(v) + " of " +
                                    std::to_string(n_vertices));
      }
    }
  }
}

void TriangleSurface::set_vertices(const std::vector<Vec3>& positions,
                                   const std::vector<Vec3>& velocities) {
  if (positions.size() != positions_.size() || velocities.size() != velocities_.size()) {
    throw std::invalid_argument("surface " + name_ + ": expected " +
                                std::to_string(positions_.size()) + " vertex positions and velocities");
  }
  positions_ = positions;
  velocities_ = velocities;
}

void TriangleSurface::set_vertices(const double* positions_xyz, const double* velocities_xyz) {
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    positions_[i] = Vec3(positions_xyz[3 * i], positions_xyz[3 * i + 1], positions_xyz[3 * i + 2]);
    velocities_[i] =
        Vec3(velocities_xyz[3 * i], velocities_xyz[3 * i + 1], velocities_xyz[3 * i + 2]);
  }
}

void TriangleSurface::advance_vertices(double dt) {
  for (std::size_t i = 0; i < positions_.size(); ++i) positions_[i] += dt * velocities_[i];
}

void TriangleSurface::rebuild_grid(double reach) {
  Vec3 lower = Vec3::Constant(INFINITY);
  Vec3 upper = Vec3::Constant(-INFINITY);
  double longest_edge = 0.0;
  for (const Triangle& t : triangles_) {
    for (int k = 0; k < 3; ++k) {
      lower = lower.cwiseMin(positions_[t[k]]);
      upper = upper.cwiseMax(positions_[t[k]]);
      longest_edge = std::max(longest_edge, (positions_[t[k]] - positions_[t[(k + 1) % 3]]).norm());
    }
  }
  if (triangles_.empty()) {
    grid_dims_ = {0, 0, 0};
    return;
  }
  lower.array() -= reach;
  upper.array() += reach;
  const Vec3 extent = upper - lower;
  // Cells about the size of a triangle grown by the reach: each triangle then
  // lands in a handful of cells and each sphere sees a handful of triangles.
  cell_size_ = std::max({2.0 * reach, longest_edge, 1e-12});
  const std::size_t budget = std::max(kMinCellBudget, kMaxCellsPerTriangle * triangles_.size());
  for (;;) {
    for (int d = 0; d < 3; ++d) {
      grid_dims_[d] = static_cast<std::size_t>(std::floor(extent[d] / cell_size_)) + 1;
    }
    if (grid_dims_[0] * grid_dims_[1] * grid_dims_[2] <= budget) break;
    cell_size_ *= 1.5;
  }
  grid_origin_ = lower;
  const std::size_t n_cells = grid_dims_[0] * grid_dims_[1] * grid_dims_[2];
  cell_start_.assign(n_cells + 1, 0);

  // Two passes over the triangles (count, then fill) into compressed rows.
  auto for_each_cell = [&](const Triangle& t, auto&& visit) {
    Vec3 lo = positions_[t[0]].cwiseMin(positions_[t[1]]).cwiseMin(positions_[t[2]]);
    Vec3 hi = positions_[t[0]].cwiseMax(positions_[t[1]]).cwiseMax(positions_[t[2]]);
    lo.array() -= reach;
    hi.array() += reach;
    std::array<std::size_t, 3> first{}, last{};
    for (int d = 0; d < 3; ++d) {
      first[d] = static_cast<std::size_t>(std::max(0.0, std::floor((lo[d] - grid_origin_[d]) / cell_size_)));
      last[d] = std::min(grid_dims_[d] - 1,
                         static_cast<std::size_t>(std::floor((hi[d] - grid_origin_[d]) / cell_size_)));
    }
    for (std::size_t i = first[0]; i <= last[0]; ++i)
      for (std::size_t j = first[1]; j <= last[1]; ++j)
        for (std::size_t k = first[2]; k <= last[2]; ++k)
          visit((i * grid_dims_[1] + j) * grid_dims_[2] + k);
  };
  for (const Triangle& t : triangles_) for_each_cell(t, [&](std::size_t c) { ++cell_start_[c + 1]; });
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_triangles_.resize(cell_start_[n_cells]);
  std::vector<std::uint32_t>& fill = next_fill_;
  fill.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for_each_cell(triangles_[t], [&](std::size_t c) {
      cell_triangles_[fill[c]++] = static_cast<std::uint32_t>(t);
    });
  }
}

bool TriangleSurface::grid_cell_of(const Vec3& x, std::size_t& cell) const {
  std::array<std::size_t, 3> index{};
  for (int d = 0; d < 3; ++d) {
    const double u = (x[d] - grid_origin_[d]) / cell_size_;
    if (!(u >= 0.0)) return false;
    index[d] = static_cast<std::size_t>(u);
    if (index[d] >= grid_dims_[d]) return false;
  }
  cell = (index[0] * grid_dims_[1] + index[1]) * grid_dims_[2] + index[2];
  return true;
}

void TriangleSurface::refresh_candidates(const ParticleStore& particles, double skin, std::size_t n_owned) {
  double largest_radius = 0.0;
  for (double r : particles.radius) largest_radius = std::max(largest_radius, r);
  // A particle is a candidate until the next rebuild, which comes before any
  // particle or vertex has moved by more than skin/2: with the triangles
  // within r + skin of its centre now, it meets no other before then.
  rebuild_grid(largest_radius + skin);
  candidates_.clear();
  candidate_start_.assign(1, 0);
  candidate_triangles_.clear();
  if (!triangles_.empty()) {
    for (std::size_t i = 0; i < std::min(n_owned, particles.size()); ++i) {
      const Vec3& x = particles.position[i];
      std::size_t cell = 0;
      if (!grid_cell_of(x, cell)) continue;
      const double reach = particles.radius[i] + skin;
      const std::size_t before = candidate_triangles_.size();
      for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const std::uint32_t t = cell_triangles_[k];
        const Triangle& tri = triangles_[t];
        const ClosestPointOnTriangle q = closest_point_on_triangle(x, positions_[tri[0]], positions_[tri[1]],
                                                                   positions_[tri[2]]);
        if ((x - q.point).squaredNorm() < reach * reach) candidate_triangles_.push_back(t);
      }
      if (candidate_triangles_.size() == before) continue;
      candidates_.push_back(static_cast<std::uint32_t>(i));
      candidate_start_.push_back(static_cast<std::uint32_t>(candidate_triangles_.size()));
    }
  }
  positions_at_rebuild_ = positions_;
}

void TriangleSurface::on_rebuild(const RebuildContext& context) {
  history_.renumber(context.new_slot_of_old);
  if (context.arrived != nullptr && !context.arrived->empty()) {  // grains from another rank, with their contacts
    auto& entries = history_.entries();
    for (const auto& a : *context.arrived) entries.push_back({a.slot, 0u, {a.history, a.normal, a.feature}});
    std::sort(entries.begin(), entries.end(), [](const auto& x, const auto& y) { return x.slot < y.slot; });
  }
  refresh_candidates(context.particles, context.skin, context.owned());
}

void TriangleSurface::collect_history(std::vector<BoundaryHistoryEntry>& out) const {
  for (const auto& e : history_.entries()) out.push_back({e.slot, e.state.triangle, e.state.history, e.state.normal});
}

void TriangleSurface::pack_sums(std::vector<double>& values) const {
  for (const Vec3& f : vertex_forces_) values.insert(values.end(), {f.x(), f.y(), f.z()});
  values.insert(values.end(), vertex_stiffness_.begin(), vertex_stiffness_.end());
  values.insert(values.end(), {sums_.force.x(), sums_.force.y(), sums_.force.z(), sums_.contacts, sums_.normal_force,
                               sums_.tunnel_events, sums_.step_work});
}

void TriangleSurface::unpack_sums(const double*& cursor) {
  for (Vec3& f : vertex_forces_) {
    f = Vec3(cursor[0], cursor[1], cursor[2]);
    cursor += 3;
  }
  for (double& s : vertex_stiffness_) s = *cursor++;
  const double local_work = sums_.step_work;
  sums_.force = Vec3(cursor[0], cursor[1], cursor[2]);
  sums_.contacts = cursor[3];
  sums_.normal_force = cursor[4];
  sums_.tunnel_events = cursor[5];
  sums_.step_work = cursor[6];
  cursor += 7;
  work_on_particles_ += sums_.step_work - local_work;  // the whole run's work, as every rank's
}

double TriangleSurface::displacement_since_rebuild() const {
  if (positions_at_rebuild_.size() != positions_.size()) return INFINITY;
  double largest2 = 0.0;
  for (std::size_t v = 0; v < positions_.size(); ++v) {
    largest2 = std::max(largest2, (positions_[v] - positions_at_rebuild_[v]).squaredNorm());
  }
  return std::sqrt(largest2);
}

double TriangleSurface::motion_bound(double dt) const {
  double fastest2 = 0.0;
  for (const Vec3& v : velocities_) fastest2 = std::max(fastest2, v.squaredNorm());
  return 2.0 * std::sqrt(fastest2) * dt;
}

void TriangleSurface::add_contact_forces(ParticleStore& particles, const StepContext& context) {
  interact(particles, *context.materials, context.dt, context.step, context.energy);
}

void TriangleSurface::set_advance_with_velocities(bool on) {
  if (on && vertical_)
    throw std::logic_error("surface " + name_ + ": a prescribed motion and vertical freedom exclude each other");
  advance_with_velocities_ = on;
}

void TriangleSurface::set_vertical_freedom(const std::optional<VerticalFreedom>& freedom) {
  if (freedom && !(freedom->mass > 0.0))
    throw std::invalid_argument("surface " + name_ + ": vertical freedom needs a positive mass, got " +
                                std::to_string(freedom->mass) + " kg");
  if (freedom && advance_with_velocities_)
    throw std::logic_error("surface " + name_ + ": a prescribed motion and vertical freedom exclude each other");
  vertical_ = freedom;
  vertical_offset_ = vertical_velocity_ = net_vertical_force_ = 0.0;
  for (Vec3& v : velocities_) v.setZero();
}

void TriangleSurface::advance(const ParticleStore& /*particles*/, const StepContext& context) {
  if (advance_with_velocities_) advance_vertices(context.dt);
  if (!vertical_) return;
  // One rigid body along z, integrated as a grain (integrator.hpp).
  const double dt = context.dt;
  net_vertical_force_ = total_force().z() + vertical_->mass * vertical_->gravity_z;
  double a = net_vertical_force_ / vertical_->mass;
  const double ahead = a * (vertical_velocity_ + 0.5 * a * dt);
  a *= 1.0 - vertical_->local_damping * (ahead > 0.0 ? 1.0 : ahead < 0.0 ? -1.0 : 0.0);
  vertical_velocity_ += a * dt;
  const double dz = vertical_velocity_ * dt;
  for (Vec3& x : positions_) x.z() += dz;
  for (Vec3& v : velocities_) v = Vec3(0.0, 0.0, vertical_velocity_);
  vertical_offset_ += dz;
}

std::size_t TriangleSurface::memory_bytes() const {
  return candidates_.capacity() * sizeof(std::uint32_t) + closest_.capacity() * sizeof(Candidate) +
         (candidate_start_.capacity() + candidate_triangles_.capacity()) * sizeof(std::uint32_t) +
         contacts_.capacity() * sizeof(SurfaceContact) +
         2 * history_.entries().capacity() * sizeof(history_.entries().front()) +
         cell_triangles_.capacity() * sizeof(std::uint32_t) +
         cell_start_.capacity() * sizeof(std::uint32_t) +
         4 * positions_.capacity() * sizeof(Vec3);
}

void TriangleSurface::find_closest(const ParticleStore& particles, double dt) {
  const std::size_t n = candidates_.size();
  closest_.resize(n);
#pragma omp parallel for schedule(static) if (n > kMinParallelItems)
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t i = candidates_[c];
    Candidate best;
    const Vec3& centre = particles.position[i];
    {
      const double r = particles.radius[i];
      double best_distance2 = r * r;
      for (std::uint32_t k = candidate_start_[c]; k < candidate_start_[c + 1]; ++k) {
        const std::uint32_t t = candidate_triangles_[k];
        const Triangle& tri = triangles_[t];
        const Vec3& a = positions_[tri[0]];
        const Vec3& b = positions_[tri[1]];
        const Vec3& cc = positions_[tri[2]];
        const ClosestPointOnTriangle q = closest_point_on_triangle(centre, a, b, cc);
        const double d2 = (centre - q.point).squaredNorm();
        // Strictly nearer wins; equal distances (a shared edge or vertex) keep
        // the lower triangle index, so the choice does not depend on the grid.
        if (d2 < best_distance2 || (best.triangle >= 0 && d2 == best_distance2 &&
                                    static_cast<std::int32_t>(t) < best.triangle)) {
          best_distance2 = d2;
          best.triangle = static_cast<std::int32_t>(t);
          best.distance2 = d2;
        }
        // Tunnelling: the centre's path over the step, relative to the
        // triangle's motion, passed through the triangle.
        if (best.tunnelled < 0) {
          const Vec3 triangle_velocity =
              (velocities_[tri[0]] + velocities_[tri[1]] + velocities_[tri[2]]) / 3.0;
          const Vec3 previous = centre - dt * (particles.velocity[i] - triangle_velocity);
          if (segment_crosses_triangle(previous, centre, a, b, cc)) {
            best.tunnelled = static_cast<std::int32_t>(t);
          }
        }
      }
    }
    closest_[c] = best;
  }
}

void TriangleSurface::collect_contacts(const ParticleStore& particles, std::int64_t step) {
  // This step's contacts in slot order, each with its history from the last
  // step (a merge: both are sorted by slot).
  // Entries of the last step without a contact now are separations.
  const auto& old_entries = history_.entries();
  next_history_.clear();
  contacts_.clear();
  separated_.clear();
  std::size_t old_index = 0;
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    const std::uint32_t i = candidates_[c];
    const Candidate& candidate = closest_[c];
    if (candidate.tunnelled >= 0) {
      if (tunnel_events_.size() < kMaxTunnelEventsKept) {
        tunnel_events_.push_back(
            {particles.id[i], static_cast<std::uint32_t>(candidate.tunnelled), step});
      }
      ++n_tunnel_events_;
    }
    while (old_index < old_entries.size() && old_entries[old_index].slot < i) {
      separated_.push_back(old_entries[old_index++]);
    }
    SurfaceContactState state;
    if (old_index < old_entries.size() && old_entries[old_index].slot == i) {
      state = old_entries[old_index++].state;
      if (candidate.triangle < 0) separated_.push_back({i, 0u, state});
    }
    if (candidate.triangle < 0) continue;
    next_history_.push_back({i, 0u, state});
    SurfaceContact contact;
    contact.slot = i;
    contact.triangle = static_cast<std::uint32_t>(candidate.triangle);
    contacts_.push_back(contact);
  }
  while (old_index < old_entries.size()) separated_.push_back(old_entries[old_index++]);
}

void TriangleSurface::release_separated(const ParticleStore& particles, const MaterialTable& materials,
                                        double dt, EnergyLedger& energy) const {
  // A contact that ends releases its springs' energy as slip (contact_law.hpp:
  // release_on_separation), so the energy balance closes.
  const double surface_young = materials.material(material_).young_modulus;
  for (const auto& entry : separated_) {
    if (!entry.state.history.active() || entry.slot >= particles.size()) continue;
    const std::size_t i = entry.slot;
    const Triangle& tri = triangles_[entry.state.triangle];
    const Vec3 surface_velocity = (velocities_[tri[0]] + velocities_[tri[1]] + velocities_[tri[2]]) / 3.0;
    const ContactKinematics kinematics = sphere_boundary_kinematics(
        entry.state.normal, entry.state.normal, 0.0, particles.radius[i], particles.velocity[i],
        particles.angular_velocity[i], surface_velocity, Vec3::Zero(), dt);
    const PairProperties& pair = materials.pair(particles.material[i], material_);
    const ContactStiffness stiffness = sphere_boundary_stiffness(
        pair, materials.material(particles.material[i]).young_modulus, particles.radius[i], surface_young);
    const ContactResponse released = release_on_separation(kinematics, stiffness, entry.state.history);
    energy.friction_dissipated += released.friction_dissipation;
    energy.rolling_dissipated += released.rolling_dissipation;
  }
}

void TriangleSurface::interact(ParticleStore& particles, const MaterialTable& materials, double dt,
                               std::int64_t step, EnergyLedger* energy) {
  std::fill(vertex_forces_.begin(), vertex_forces_.end(), Vec3::Zero());
  std::fill(vertex_stiffness_.begin(), vertex_stiffness_.end(), 0.0);
  contacts_.clear();
  sums_ = Sums{};
  sums_.tunnel_events = static_cast<double>(n_tunnel_events_);
  if (candidates_.empty() || triangles_.empty()) {
    history_.entries().clear();
    contact_couples_.clear();
    return;
  }
  find_closest(particles, dt);
  collect_contacts(particles, step);
  if (energy != nullptr) release_separated(particles, materials, dt, *energy);
  const std::size_t n_contacts = contacts_.size();
  contact_couples_.resize(n_contacts);
  contact_energy_.resize(n_contacts);

  const Material& surface_material = materials.material(material_);
#pragma omp parallel for schedule(static) if (n_contacts > kMinParallelItems)
  for (std::size_t c = 0; c < n_contacts; ++c) {
    SurfaceContact& contact = contacts_[c];
    SurfaceContactState& state = next_history_[c].state;
    const std::size_t i = contact.slot;
    const Triangle& tri = triangles_[contact.triangle];
    const Vec3& centre = particles.position[i];
    const ClosestPointOnTriangle q = closest_point_on_triangle(
        centre, positions_[tri[0]], positions_[tri[1]], positions_[tri[2]]);
    const Vec3 offset = centre - q.point;
    const double distance = offset.norm();
    const double r = particles.radius[i];
    // A centre exactly on the surface has no defined side: push along the
    // triangle's normal (the counter-clockwise side).
    const Vec3 normal = distance > 0.0 ? Vec3(offset / distance)
                                       : Vec3((positions_[tri[1]] - positions_[tri[0]])
                                                  .cross(positions_[tri[2]] - positions_[tri[0]])
                                                  .normalized());
    const bool new_contact = state.normal.squaredNorm() == 0.0;
    const Vec3 previous_normal = new_contact ? normal : state.normal;
    const Vec3 surface_velocity = q.shape[0] * velocities_[tri[0]] +
                                  q.shape[1] * velocities_[tri[1]] +
                                  q.shape[2] * velocities_[tri[2]];
    const double overlap = r - distance;
    const ContactKinematics kinematics = sphere_boundary_kinematics(
        normal, previous_normal, overlap, r, particles.velocity[i], particles.angular_velocity[i],
        surface_velocity, Vec3::Zero(), dt);
    const PairProperties& pair = materials.pair(particles.material[i], material_);
    const ContactStiffness stiffness =
        sphere_boundary_stiffness(pair, materials.material(particles.material[i]).young_modulus,
                                  r, surface_material.young_modulus);
    ContactHistory& history = state.history;
    const ContactResponse response =
        pair.rolling
            ? (pair.twisting ? evaluate_contact<true, true>(kinematics, stiffness, history)
                             : evaluate_contact<true, false>(kinematics, stiffness, history))
            : (pair.twisting ? evaluate_contact<false, true>(kinematics, stiffness, history)
                             : evaluate_contact<false, false>(kinematics, stiffness, history));
    state.normal = normal;
    state.triangle = contact.triangle;
    // Body 1 is the surface, body 2 the sphere (contact_law.hpp conventions).
    const Vec3 force_on_sphere = -response.force_on_1;
    const Vec3 arm = -(r - 0.5 * overlap) * normal;  // sphere centre -> contact point
    particles.force[i] += force_on_sphere;
    particles.torque[i] += arm.cross(force_on_sphere) + response.couple_on_2;
    contact.shape = q.shape;
    contact.point = q.point;
    contact.normal = normal;
    contact.overlap = overlap;
    contact.force_on_surface = response.force_on_1;
    contact.normal_force = response.normal_force;
    contact.spring = std::max(stiffness.normal, stiffness.tangential);
    contact_couples_[c] = -response.couple_on_2;
    const ContactElasticEnergy elastic = contact_elastic_energy(stiffness, overlap, history);
    contact_energy_[c] = {elastic.normal,
                          elastic.tangential,
                          elastic.rolling + elastic.twisting,
                          response.friction_dissipation,
                          response.rolling_dissipation,
                          dt * force_on_sphere.dot(surface_velocity)};
  }

  // Paper eq. 13: F_i = N_i (F_N + F_T), summed over the contacts (serial, in
  // contact order, so the sums do not depend on the thread count).
  for (std::size_t c = 0; c < n_contacts; ++c) {
    const SurfaceContact& contact = contacts_[c];
    const Triangle& tri = triangles_[contact.triangle];
    for (int k = 0; k < 3; ++k) {
      vertex_forces_[tri[k]] += contact.shape[k] * contact.force_on_surface;
      vertex_stiffness_[tri[k]] += contact.shape[k] * contact.spring;
    }
    if (energy != nullptr) {
      const ContactEnergy& e = contact_energy_[c];
      energy->elastic_normal += e.normal;
      energy->elastic_tangential += e.tangential;
      energy->elastic_rolling += e.rolling;
      energy->friction_dissipated += e.friction;
      energy->rolling_dissipated += e.rolling_slip;
      energy->boundary_work += e.work_on_particle;
      work_on_particles_ += e.work_on_particle;
      sums_.step_work += e.work_on_particle;
    }
    sums_.force += contact.force_on_surface;
    sums_.normal_force += contact.normal_force;
  }
  sums_.contacts = static_cast<double>(n_contacts);
  sums_.tunnel_events = static_cast<double>(n_tunnel_events_);
  history_.entries().swap(next_history_);
}

Vec3 TriangleSurface::total_moment(const Vec3& origin) const {
  Vec3 sum = Vec3::Zero();
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    sum += (contacts_[c].point - origin).cross(contacts_[c].force_on_surface) + contact_couples_[c];
  }
  return sum;
}

double TriangleSurface::last_power_on_surface() const {
  double power = 0.0;
  for (std::size_t v = 0; v < vertex_forces_.size(); ++v) power += vertex_forces_[v].dot(velocities_[v]);
  return power;
}

TriangleSurface make_cylinder_surface(const std::string& name, const Vec3& start, const Vec3& axis,
                                      double length, double radius, std::size_t n_around,
                                      std::size_t n_along, std::uint16_t material) {
  if (n_around < 3 || n_along < 1 || !(radius > 0.0) || !(length > 0.0)) {
    throw std::invalid_argument("cylinder surface " + name +
                                ": needs >= 3 vertices around, >= 1 segment along, radius and length > 0");
  }
  const Vec3 e_axis = axis.normalized();
  // Two unit vectors across the axis.
  const Vec3 helper = std::abs(e_axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = e_axis.cross(helper).normalized();
  const Vec3 e2 = e_axis.cross(e1);
  const double pi = 3.14159265358979323846;
  std::vector<Vec3> positions;
  positions.reserve(n_around * (n_along + 1));
  for (std::size_t j = 0; j <= n_along; ++j) {
    const Vec3 ring_centre = start + (length * double(j) / double(n_along)) * e_axis;
    for (std::size_t k = 0; k < n_around; ++k) {
      const double angle = 2.0 * pi * double(k) / double(n_around);
      positions.push_back(ring_centre + radius * (std::cos(angle) * e1 + std::sin(angle) * e2));
    }
  }
  std::vector<TriangleSurface::Triangle> triangles;
  triangles.reserve(2 * n_around * n_along);
  for (std::size_t j = 0; j < n_along; ++j) {
    for (std::size_t k = 0; k < n_around; ++k) {
      const auto v = [&](std::size_t ring, std::size_t around) {
        return static_cast<std::uint32_t>(ring * n_around + around % n_around);
      };
      // Counter-clockwise seen from outside: e1 -> e2 -> axis is right-handed.
      triangles.push_back({v(j, k), v(j, k + 1), v(j + 1, k + 1)});
      triangles.push_back({v(j, k), v(j + 1, k + 1), v(j + 1, k)});
    }
  }
  TriangleSurface surface(name, positions.size(), std::move(triangles), material);
  surface.set_vertices(positions, std::vector<Vec3>(positions.size(), Vec3::Zero()));
  return surface;
}

std::string TriangleSurface::first_tunnelling() const {
  if (tunnel_events_.empty()) return {};
  const TunnelEvent& e = tunnel_events_.front();
  std::ostringstream out;
  out << "particle " << e.particle_id << " crossed triangle " << e.triangle << " of '" << name() << "' in step "
      << e.step;
  return out.str();
}

}  // namespace fdcosim::dem
