// The coupler's part of a checkpoint of the start of step m
// (checkpoint_store.hpp): what it needs to go on from step m as if the run
// had never stopped.
//
// The solvers' checkpoints are taken at the start of step m, before any of
// its work. The coupler's state at that cut is: the time line (the initial
// step and every change a solver asked for during steps before m), the run
// length and FE subcycles in effect, the stable steps the solvers last
// reported, and the messages that cross the cut: made from data of steps
// before m, used by steps from m on. serial has none; parallel sends the FE
// the DEM forces of step m - 1 for its step m; pipelined the DEM forces of
// m - 2 and m - 1 for the FE's steps m and m + 1, and the FE positions of
// m - 1 for the DEM's step m. With lag_compensation also the DEM forces of
// m - 1 that the next extrapolation reads.
//
// coupler_state.h5: attributes of /coupler: format, step, time, initial_dt,
// initial_n_steps, initial_subcycles, fe_stable_dt, dem_stable_dt, scheme;
// /coupler/dt_changes (rows effective_step, dt, n_steps, fe_subcycles);
// /coupler/fe_forces/<step> (node forces), /coupler/dem_positions/<step>,
// /coupler/dem_velocities/<step> (vertex arrays), /coupler/previous_dem_forces.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fdcosim/coupler/trace.hpp"

namespace fdcosim::coupler {

struct CouplerCheckpoint {
  std::uint64_t step = 0;
  double time = 0.0;
  double initial_dt = 0.0;
  std::uint64_t initial_n_steps = 0;     ///< the run's length and FE subcycles at START
  std::uint32_t initial_subcycles = 1;
  std::vector<TraceDtChange> dt_changes;  ///< in order; those past `step` are still to be announced
  double fe_stable_dt = 0.0, dem_stable_dt = 0.0;
  std::string scheme;
  std::map<std::uint64_t, std::vector<double>> fe_forces;       ///< node forces of the FE's steps m, ...
  std::map<std::uint64_t, std::vector<double>> dem_positions;   ///< vertex positions of the DEM's steps m, ...
  std::map<std::uint64_t, std::vector<double>> dem_velocities;  ///< and their velocities
  std::vector<double> previous_dem_forces;                      ///< lag_compensation's f_{m-1}
};

/// Writes `state` to `path` atomically (durable_file.hpp).
void write_coupler_checkpoint(const std::filesystem::path& path, const CouplerCheckpoint& state);

/// Reads what write_coupler_checkpoint wrote; throws CheckpointError naming
/// the file when it is unreadable or of another format.
CouplerCheckpoint read_coupler_checkpoint(const std::filesystem::path& path);

}  // namespace fdcosim::coupler
