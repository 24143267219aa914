// Results of an FE run in DIR/fe.h5 (HDF5) with DIR/fe.xdmf beside it so
// ParaView opens the displacement snapshots on the pipe mesh.
//
// fe.h5 layout:
//   /mesh/points (N x 3, m), /mesh/hexahedra (E x 8, VTK order)
//   /interface/node_ids, /interface/quads (outer surface handed to the coupler)
//   /interface/initial_forces (coupled runs: N x 3, N, the soil's nodal forces
//       averaged over the second half of the hold before the pull starts —
//       the initial pressures of the paper's Table 3 are computed from them)
//   /series/{time, leading_end_displacement, pull_force, gauge_strain,
//            kinetic_energy, internal_energy, out_of_balance, time_step}
//       (one value per sample; the energies in J, internal = the work of f_int)
//   /profiles/NNNN/<line>/{x, ux, uy, uz, x_mid, axial_strain}
//       attributes of NNNN: time, leading_end_displacement, label
//       lines: springline, upper_haunch, crown, springline_negative_y, invert, lower_haunch
//   /fields/NNNN/displacement (N x 3, m), the snapshot of profile NNNN
//   /run attributes: material, version, gauge_position, damping_coefficient, ...
//   /summary: the run's pull-out numbers (pullout_summary.hpp), also in
//       DIR/fe_summary.json: a JSON object is a group, a number or text an
//       attribute (null, a location no node lies in, is NaN)
// Samples are flushed to the file every few hundred and at close, so a run
// that fails keeps what it wrote. A resumed run continues the copy of the
// file its checkpoint kept (coupled_checkpoint.hpp).
#pragma once

#include <fdcosim/fe/pipe_model.hpp>
#include <fdcosim/fe/pipe_monitors.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fdcosim::fe {

class H5File;

struct SeriesSample {
  double time, leading_end_displacement, pull_force, gauge_strain, kinetic_energy, internal_energy, out_of_balance,
      time_step;
  // The energy balance (explicit_solver.hpp): the work of the actuators (the
  // pull), of the loads (the soil in a coupled run) and the damping's loss.
  double actuator_work, load_work, damping_loss;
};

class ResultsWriter {
 public:
  /// What a file written so far holds beyond its datasets (a checkpoint
  /// keeps it): the times of its snapshots, for fe.xdmf.
  struct State {
    std::vector<double> snapshot_times;
  };

  /// Starts DIR/fe.h5 afresh: the mesh and the interface.
  ResultsWriter(const std::filesystem::path& directory, const PipeModel& model);
  /// Continues DIR/fe.h5 as a checkpoint left it (a resumed run): nothing
  /// in it is rewritten, samples and snapshots are added after those it
  /// holds, and fe.xdmf is rewritten for its snapshots. Throws
  /// std::runtime_error, naming the file, if its mesh is not the model's.
  ResultsWriter(const std::filesystem::path& directory, const PipeModel& model, const State& continued);
  ~ResultsWriter();

  /// True when this writer continues a file a checkpoint left.
  bool continues_file() const { return continues_file_; }
  /// The state after flush() (throws std::logic_error with samples pending).
  State state() const;

  void run_attribute(const std::string& name, double value);
  void run_attribute(const std::string& name, const std::string& value);
  void add_sample(const SeriesSample& sample);
  /// A profile snapshot (and the displacement field for ParaView); returns
  /// its name, /profiles/NAME.
  std::string add_snapshot(const std::string& label, double time, double leading_end_displacement,
                    const std::vector<double>& displacement);
  /// The soil's interface nodal forces before the pull (n_interface x 3).
  void write_initial_interface_forces(const std::vector<double>& forces);
  /// /summary and DIR/fe_summary.json; once per run (the attributes are
  /// created, not overwritten).
  void write_summary(const nlohmann::ordered_json& summary);
  /// Writes pending samples and flushes the file.
  void flush();

  const std::filesystem::path& h5_path() const { return h5_path_; }

 private:
  void write_xdmf() const;

  const PipeModel& model_;
  std::filesystem::path directory_, h5_path_;
  std::unique_ptr<H5File> file_;
  std::vector<SeriesSample> pending_;
  std::vector<double> snapshot_times_;
  bool continues_file_ = false;
};

}  // namespace fdcosim::fe
