// The interface every boundary of the DEM implements: planar walls
// (planar_wall.hpp), servo walls, moving triangle surfaces. A boundary finds
// its own contacts with the particles (at neighbour-list rebuilds, with the
// cell grid and the Verlet skin), evaluates the same contact law as the
// particles (contact_law.hpp: sphere_boundary_kinematics, evaluate_contact)
// with its own per-contact history, adds forces and torques to the particles
// and accumulates the reaction on itself and the work it does.
//
// Call order, every step (Simulation::step = prepare_step + finish_step):
//   1. if a rebuild is due (a particle or a boundary moved more than skin/2
//      since the last one; an external boundary counted with its
//      motion_bound() for the coming step): particles are re-sorted, then
//      on_rebuild();
//   2. add_contact_forces() (after the particle–particle forces, on one
//      thread), in the order the boundaries were added, external ones last;
//   3. the particles are integrated (positions to t + dt);
//   4. advance(): prescribed motion, servo control.
#pragma once

#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/energy.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace fdcosim::dem {

class CellGrid;
class MaterialTable;

/// A boundary's contact history of one grain, carried with the grain when it
/// moves to another rank (domain_decomposition.hpp): the slot, the
/// boundary's feature (a triangle; 0 for a plane), the springs and the
/// contact normal of the last step (for the frame rotation of a surface).
struct BoundaryHistoryEntry {
  std::uint32_t slot = 0;
  std::uint32_t feature = 0;
  ContactHistory history;
  Vec3 normal = Vec3::Zero();
};

/// What a boundary may use at a rebuild.
struct RebuildContext {
  const ParticleStore& particles;  ///< already in the new order
  const CellGrid& grid;            ///< cell list of the new order
  /// old slot -> new slot (kRemovedSlot for a removed particle), to renumber
  /// per-particle history (ParticleKeyedHistory::renumber).
  const std::vector<std::uint32_t>& new_slot_of_old;
  double skin;        ///< Verlet skin: keep candidates within r + skin
  double max_radius;  ///< largest particle radius
  /// Slots [0, n_owned) are this rank's grains, the rest ghosts of its
  /// neighbours' (a distributed run, domain_decomposition.hpp): a boundary
  /// touches only its own, the ghosts' owners touch theirs.
  std::size_t n_owned = static_cast<std::size_t>(-1);
  /// Histories of grains that arrived from another rank, in the new slots
  /// (nullptr: none), to be taken up with the renumbered ones.
  const std::vector<BoundaryHistoryEntry>* arrived = nullptr;
  std::size_t owned() const { return std::min(n_owned, particles.size()); }
};

/// What a boundary may use in a step.
struct StepContext {
  double dt = 0.0;
  double time = 0.0;          ///< t at the start of the step
  std::int64_t step = 0;
  const MaterialTable* materials = nullptr;
  /// Non-null when energy is tracked: add the elastic energy held in this
  /// boundary's contacts, the dissipation and the work done on the particles
  /// by the boundary's motion (dt F_on_particle · v_boundary).
  EnergyLedger* energy = nullptr;
};

class Boundary {
 public:
  virtual ~Boundary() = default;

  virtual std::string name() const = 0;

  /// Refresh the candidate contacts (particles within r + skin) and renumber
  /// the history after a re-sort.
  virtual void on_rebuild(const RebuildContext& context) = 0;

  /// Largest displacement of the boundary's geometry since its last
  /// on_rebuild(); the simulation rebuilds when it exceeds skin/2.
  virtual double displacement_since_rebuild() const { return 0.0; }

  /// A bound on how far the geometry moves in the next step of `dt`, for a
  /// boundary moved from outside (Simulation::add_boundary external): the
  /// rebuild is decided before its next position is known.
  virtual double motion_bound(double /*dt*/) const { return 0.0; }

  /// Adds contact forces and torques to particles.force / particles.torque.
  virtual void add_contact_forces(ParticleStore& particles, const StepContext& context) = 0;

  /// Called after the particles moved to t + dt (move, servo).
  virtual void advance(const ParticleStore& /*particles*/, const StepContext& /*context*/) {}

  /// Total force the particles exerted on this boundary in the last step, N.
  virtual Vec3 force() const = 0;

  /// Number of particles touching it in the last step.
  virtual std::size_t n_contacts() const = 0;

  /// Particles found behind the boundary (tunnelled through it) so far: they
  /// are reported, never silently lost.
  virtual std::size_t n_tunnelled() const { return 0; }
  /// The first of them, in words (the grain, where, the step); "" if none.
  virtual std::string first_tunnelling() const { return {}; }

  /// Bytes held (candidates, history), for the memory figure of the bench.
  virtual std::size_t memory_bytes() const { return 0; }

  // ---- a distributed run (domain_decomposition.hpp) ----
  /// Appends the active contact histories (slots of the current order), for
  /// grains that move to another rank. A boundary without history: nothing.
  virtual void collect_history(std::vector<BoundaryHistoryEntry>& /*out*/) const {}
  /// Appends what the ranks sum over in a step (the reaction, the contact
  /// count and whatever its advance() reads), after its contact forces...
  virtual void pack_sums(std::vector<double>& /*values*/) const {}
  /// ...and takes the sums back, in the same order, before advance(): every
  /// rank then moves the boundary the same way.
  virtual void unpack_sums(const double*& /*cursor*/) {}
};

}  // namespace fdcosim::dem
