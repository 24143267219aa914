// The soil's side of a coupled pull-out between its exchanges with the
// coupler: what its loop carries from one coupling step to the next, and
// the outputs it writes. pullout_scene.cpp runs it against the coupler;
// tests run it against a prescribed motion of the pipe.
//
//   PulloutSoilRun run(settings, soil, start.vertex_coordinates, results, link.dt());
//   per step n (taken to t, the vertices at `positions`):
//     run.after_step(n, t, positions, link.n_steps());
//   run.finish();
//
// After each step: the leading end's displacement (snapshot_schedule.hpp),
// the side and front walls held at their stress once the pull starts
// ([dem.pull] side_walls / front_wall = "stress"), the snapshots due (paper
// Figures 15-16) and the soil stress kept at them, and every
// record_interval a row of dem_interface.csv (the soil's force on the pipe,
// its contacts, the walls' stresses, the tunnelling count, the largest
// overlap) and of dem_energy.csv (the soil's energy ledger and the work of
// the pipe on the grains). finish() closes the series (their .h5), writes
// the last snapshot, dem_summary.json and dem_state.h5.
// pullout_checkpoint.hpp writes and reads all of it for a resumed run.
//
// A distributed DEM (domain_decomposition.hpp): every rank runs this, rank 0
// alone writes the files; what they hold is summed over the ranks (the
// interface's forces and contacts, the walls, the energy) or gathered on
// rank 0 (the snapshots' grains and contacts, the soil stress).
#pragma once

#include "fdcosim/dem/io/output.hpp"
#include "fdcosim/dem/scenes/coupled.hpp"
#include "fdcosim/dem/scenes/snapshot_schedule.hpp"
#include "fdcosim/dem/scenes/soil_stress_summary.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace fdcosim::dem {

/// The numbers the coupled loop reads from one step to the next.
struct PulloutLoopState {
  /// The stable step announced to the coupler (s): the grains' own, lowered
  /// when the interface springs against the pipe's masses need it.
  double announced_step = 0.0;
  double shortest_interface_step = INFINITY;  ///< s, the least the springs allowed
  double leading_end_displacement = 0.0;      ///< m, at the last step
  bool walls_held = false;                    ///< the pull started: walls at their stress
  /// A row of the series every this many steps (from the first coupling step).
  std::uint64_t record_every = 1;
};

class PulloutSoilRun {
 public:
  /// The outputs in `results`, the soil's energy bookkeeping started
  /// ([dem.output] energy_balance); `reference_coordinates`: the interface's
  /// 3V vertex coordinates of START; `dt`: the first coupling step.
  PulloutSoilRun(const SceneSettings& settings, CoupledSoil& soil, const std::vector<double>& reference_coordinates,
                 const std::filesystem::path& results, double dt);

  /// After coupling step n, taken to `time` with the vertices at
  /// `positions` (3V); `n_steps`: the run's steps (its last row is recorded).
  void after_step(std::uint64_t n, double time, const double* positions, std::uint64_t n_steps);
  /// The end of the run: the series' .h5, the last snapshot, the soil stress
  /// summary (dem_summary.json) and the soil's state (dem_state.h5).
  void finish();

  CoupledSoil& soil() { return soil_; }
  /// This rank writes the files (rank 0; the only rank when not distributed).
  bool writes() const { return series_.has_value(); }
  PulloutLoopState& loop() { return loop_; }
  TimeSeries& interface_series() { return *series_; }
  /// Null without [dem.output] energy_balance.
  TimeSeries* energy_series() { return energy_series_ ? &*energy_series_ : nullptr; }
  SnapshotWriter& snapshots() { return *snapshots_; }
  SnapshotSchedule& snapshot_schedule() { return snapshot_schedule_; }
  SoilStressSummary& soil_stress() { return soil_stress_; }

 private:
  void hold_walls_at_pull_start(double time);
  void record(double time);
  /// A snapshot and the soil stress at it (collective when distributed).
  void snapshot(const std::string& reason);

  CoupledSoil& soil_;
  std::filesystem::path results_;
  bool snapshots_on_, sides_by_stress_, front_by_stress_;
  LeadingEnd leading_end_;
  PulloutLoopState loop_;
  std::optional<SnapshotWriter> snapshots_;  // rank 0's
  SnapshotSchedule snapshot_schedule_;
  SoilStressSummary soil_stress_;
  std::optional<TimeSeries> series_;  // rank 0's
  std::optional<TimeSeries> energy_series_;
};

}  // namespace fdcosim::dem
