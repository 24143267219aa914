// Full state of a DEM run in one HDF5 file, so that a run restarted from it
// continues exactly as the run that wrote it (bitwise, for the same thread
// count): particles in their current slot order with every field that the
// next step reads, time, step and dt, the history of every sphere–sphere
// contact (keyed by particle ids), the state of every boundary (planar and
// servo walls: position, velocity, servo mode and settings, contact
// histories; triangle surfaces: vertex positions and velocities, contact
// histories with their last normals; their tunnelling counts and the
// surfaces' work on the grains), the energy ledger, and what the run's
// guards carry across steps (the largest overlap seen, the energy guard's
// work, Simulation::MonitorState).
//
// How the exactness is obtained: the neighbour list (its rows, its thread
// partition, the particles' sorting) is not stored; instead save_state asks
// the saving simulation for a neighbour rebuild at its next step, and
// load_state rebuilds at once from the same particle arrays, then puts the
// saved histories into the fresh list. Both runs therefore take their next
// step from identical arrays. (A run that never saved would rebuild at other
// steps and differ at round-off level, as two runs with different skins do.)
//
// File layout (all SI): /state @time @step @dt @format (2; a file of
// format 1 loads with the counters and monitors started afresh);
// /state/particles/*; /state/pairs/{ids, shear_force, rolling_moment,
// twisting_moment}; /state/boundaries/<k>/... with @name and @kind (walls
// @n_tunnelled @first_tunnelling; surfaces @work_on_particles
// @n_tunnel_events, tunnel_events (K x 3: particle id, triangle, step));
// /state/energy (ledger); /state/monitors/{largest_overlap_seen (ratio,
// overlap, time), largest_overlap_seen_ids} @largest_overlap_seen_step
// @overlap_warned @absolute_work @energy_initial_pending.
#pragma once

#include <fdcosim/dem/engine/simulation.hpp>

#include <filesystem>
#include <stdexcept>

namespace fdcosim::dem {

class StateFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes the state (and asks `simulation` for a rebuild at its next step).
/// A distributed run (collective): rank 0 writes the whole run, the grains
/// in the order of their ids, so that the file does not depend on the rank
/// count; it loads on any number of ranks.
void save_state(Simulation& simulation, const std::filesystem::path& path);

/// Reads a state into `simulation`, which must have been built with the same
/// materials and the same boundaries in the same order (the scene code that
/// made the saved run); its particles are replaced. Throws StateFileError
/// naming what does not match. A distributed `simulation` (collective):
/// every rank reads the file and keeps its own grains and their histories.
void load_state(Simulation& simulation, const std::filesystem::path& path);

}  // namespace fdcosim::dem
