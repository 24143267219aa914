// The DEM's part of a checkpoint of the coupled pull-out (coupler/README.md,
// "Checkpoints and resume"): everything PulloutSoilRun and its soil carry
// into coupling step n, in one HDF5 file written at the top of step n,
// before any of its work, so that a run resumed from it continues as the
// run that wrote it: bitwise, at the same thread count (state_io.hpp says
// how the neighbour list is made to agree).
//
// File (kPulloutCheckpointFile in the request's directory), all SI:
//   /state/...                    the soil (state_io.hpp: grains, contact
//                                 histories, walls, servos, membrane, the
//                                 interface surface, energy ledger, guards)
//   /checkpoint @format @step @time @threads @grains
//   /checkpoint/loop              @announced_step @shortest_interface_step
//                                 @leading_end_displacement @walls_held
//                                 @record_every (PulloutLoopState)
//   /checkpoint/snapshot_schedule pending (m) @first_step_done @pull_started
//   /checkpoint/snapshots         time, counts (F x 4: particles, contacts,
//                                 interface vertices, triangles) @file_<k>;
//                                 first_ids, first_positions (K x 3): the
//                                 displacement field's origin
//   /checkpoint/soil_stress/{before_pull,pulled}   (when kept) @reason
//                                 @leading_end_displacement, centre_x,
//                                 force_times_branch (K x 3), lower, upper
//   /checkpoint/series/{dem_interface,dem_energy}  one dataset per column
//                                 (every row so far) @rows @csv_bytes
//
// A resumed run writes its CSVs again from these rows (the same bytes as
// the interrupted run's up to the checkpoint, whatever it wrote after),
// keeps the snapshot files written before the checkpoint and removes those
// after it, so that its output folder ends as an uninterrupted run's.
#pragma once

#include "fdcosim/dem/scenes/pullout_run.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fdcosim::dem {

/// The part's file name inside the checkpoint's directory.
inline constexpr const char* kPulloutCheckpointFile = "dem_checkpoint.h5";
/// /checkpoint@format written and read; bump when the layout changes.
inline constexpr std::int64_t kPulloutCheckpointFormat = 1;

/// Writes the part of step `step` (its start, at `time`) into `directory`
/// (which exists), under a partial name then committed (fsync, rename);
/// returns its files, the main one first. Call before any of the step's
/// work. Throws std::runtime_error naming the file and the reason (a full
/// disk, ...); no file of that name is left half written.
std::vector<std::filesystem::path> write_pullout_checkpoint(const std::filesystem::path& directory,
                                                            std::uint64_t step, double time, PulloutSoilRun& run);

/// Puts the part `file` of step `step` at `time` into `run`, whose soil is
/// built from the same case and packing with its interface attached, and
/// whose outputs are fresh (PulloutSoilRun's constructor). Throws
/// std::runtime_error naming the file and what does not match (another
/// format, step or time, another number of grains or other boundaries, a
/// missing or damaged part, a snapshot of the output folder missing).
void read_pullout_checkpoint(const std::filesystem::path& file, std::uint64_t step, double time,
                             PulloutSoilRun& run);

}  // namespace fdcosim::dem
