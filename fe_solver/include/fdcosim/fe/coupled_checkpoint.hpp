// The FE participant's part of a checkpoint of the coupled run
// (coupler/README.md, "Checkpoints and resume"): its state at the start of
// coupling step n, before any of the step's work, in two files inside the
// checkpoint's directory, each written under a partial name and committed
// whole (common/durable_file.hpp):
//
//   fe_state.h5   the part's main file (the one START names on resume):
//     /            format (the layout's version), step, time, results_file
//     /model       what the state must fit: nodes, elements, nodes per
//                  element, interface nodes, incompatible modes, material,
//                  kinematics, damping
//     /solver      ExplicitSolver::State (u, v_{n-1/2}, f_int, P and the
//                  energy bookkeeping's arrays, the step, the time, the
//                  deferred-f_int flag, the energies), /solver/internal the
//                  material history and the incompatible modes
//     /simulation  the last stable step and the one the coupler was told
//     /loop        CoupledLoopState (the hold's interface forces, ...)
//     /recorder    RunRecorder::State, /recorder/summary the summary's
//     /results     ResultsWriter::State (the snapshots' times)
//   fe.h5         a copy of the results file as it stood at that step
//                 (flushed first)
//
// Every array is stored as the doubles it holds, so a resumed run continues
// bit for bit. A resumed run copies fe.h5 back into its output directory
// (restore_results_file), continues it (ResultsWriter's continuing
// constructor) and restores the rest (read_coupled_checkpoint).
#pragma once

#include <fdcosim/fe/coupled_step.hpp>
#include <fdcosim/fe/pipe_simulation.hpp>
#include <fdcosim/fe/results_writer.hpp>
#include <fdcosim/fe/run_recorder.hpp>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fdcosim::fe {

/// The names of the part's files inside a checkpoint's directory.
inline constexpr const char* checkpoint_state_file_name = "fe_state.h5";
inline constexpr const char* checkpoint_results_file_name = "fe.h5";
/// The layout's version, stored as /format: a part of another is refused.
inline constexpr std::int64_t checkpoint_format = 1;

/// Writes the part of the checkpoint of coupling step `step` (at `time`,
/// before any of the step's work) into `directory`: flushes `writer` and
/// copies its file, then writes the state. Returns the files written, the
/// state file first. Throws common::DurableFileError or std::runtime_error
/// naming the file and the reason (a full disk, ...); a file that failed is
/// not left under its final name.
std::vector<std::filesystem::path> write_coupled_checkpoint(const std::filesystem::path& directory, std::uint64_t step,
                                                            double time, const PipeSimulation& simulation,
                                                            const CoupledLoopState& loop, const RunRecorder& recorder,
                                                            ResultsWriter& writer);

/// The results writer's state a part holds (read before the writer that
/// continues the file is made). Throws std::runtime_error as
/// read_coupled_checkpoint.
ResultsWriter::State read_checkpoint_results_state(const std::filesystem::path& state_file);

/// Copies the part's copy of fe.h5 (beside `state_file`) over
/// `results_directory`/fe.h5, atomically: the file a killed run may have
/// left torn is replaced by the one of the checkpoint's step.
void restore_results_file(const std::filesystem::path& state_file, const std::filesystem::path& results_directory);

/// Restores `simulation` (built from the same case), the loop's state and
/// the recorder's from the part's state file. Throws std::runtime_error
/// naming the file and what differs (expected vs found) for a part of
/// another format, of another step or time than `step` / `time` (the
/// coupler's START), or of another model; and for a file that cannot be
/// read (truncated, not HDF5).
void read_coupled_checkpoint(const std::filesystem::path& state_file, std::uint64_t step, double time,
                             PipeSimulation& simulation, CoupledLoopState& loop, RunRecorder& recorder);

}  // namespace fdcosim::fe
