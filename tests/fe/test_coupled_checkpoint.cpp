// The FE's part of a checkpoint of the coupled run (coupled_checkpoint.hpp).
//
// A pipe is driven through 2N coupling steps by the coupled loop's own step
// functions (coupled_step.hpp: three substeps per coupling step, the last
// leaving f_int(u_{n+1}) to the next step, as run_coupled does) against
// synthetic soil forces that change every step, with a checkpoint at step N.
// A second pipe built from the same case runs past N, is cut off (its
// results file then torn, as a SIGKILL may leave it), and a third, built
// afresh, resumes from the checkpoint and runs to 2N. The resumed run must
// take the same steps as the run left alone: the displacements, the pull
// force and the energies of every step, and at the end fe.h5 (every dataset
// and attribute), fe.xdmf and fe_summary.json, all bit for bit. Bitwise is
// the right tolerance: the resumed run does the same floating-point
// operations in the same order on the same stored doubles (HDF5 keeps them
// exactly), so any difference at all is state the checkpoint lost, which a
// tolerance would hide while it grew.
//
// The hold before the pull ([fe.pull] start_time) spans the checkpoint, so
// the average of the soil's initial forces is carried across it, and the
// profile snapshots fall on either side of it. Linear with incompatible
// modes (their amplitudes are state), and Kondner with the stable step
// re-evaluated every 7 substeps (a step that re-evaluates it is completed
// at once, so the deferred flag differs from step to step); and a pipe that
// stiffens as it stretches, whose stable step falls on either side of the
// checkpoint, so that the coupler is told a new one.
//
// A part of another format, of another model or a truncated part is refused
// with an error naming the file and what differs; a part that cannot be
// written fails naming the file and the system's reason, and leaves no file
// under its final name.
#include "fe_test_support.hpp"

#include <fdcosim/common/hdf5_file.hpp>
#include <fdcosim/fe/coupled_checkpoint.hpp>
#include <fdcosim/fe/coupled_step.hpp>

#include <hdf5.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fdcosim::fe {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t subcycles = 3;
constexpr std::uint64_t checkpoint_step = 20;  // N
constexpr std::uint64_t end_step = 2 * checkpoint_step;

const char* linear_material = R"(
[fe.material]
law = "linear_elastic"
youngs_modulus = 550e6
poisson_ratio = 0.46
)";
const char* kondner_material = R"(
[fe.material]
law = "kondner"
)";
// Stiff enough that the stable step falls by more than 1 % (the coupler is
// told) once before the checkpoint and four times after it: the stable step
// last told is state.
const char* stiffening_material = R"(
[fe.material]
law = "strain_stiffening"
kappa = 4000.0
)";

// The pulled pipe with a hold of `hold` s before the pull and profiles at
// the start and at `profile` m of pull.
std::string pipe_case(const std::string& material, double hold, double profile, int elements_around = 8) {
  std::ostringstream pull_keys;
  pull_keys.precision(17);
  pull_keys << "start_time = " << hold;
  std::ostringstream output;
  output.precision(17);
  output << "[fe.output]\nprofiles_at = [0.0, " << profile << "]\n";
  return testing::pulled_pipe(output.str() + material, pull_keys.str(), elements_around);
}

// The coupling step: three substeps of 0.8 times the stable step.
double coupling_step(const std::string& material) {
  const PipeSimulation probe(testing::settings_from(pipe_case(material, 0.0, 0.0)));
  return subcycles * 0.8 * probe.last_stable_step();
}

// The soil's nodal forces of step n, standing in for the DEM's.
std::vector<double> soil_forces(std::size_t n_interface, std::uint64_t n) {
  std::vector<double> forces(3 * n_interface);
  for (std::size_t k = 0; k < forces.size(); ++k)
    forces[k] = (k % 3 == 0 ? -2.0 : 0.5 + 0.1 * double(k % 7)) * (1.0 + 0.01 * double(n % 13));
  return forces;
}

// The FE side of run_coupled without the messages.
class CoupledPipe {
 public:
  // A fresh run writing into `output`, or one resumed from `resume_state`.
  CoupledPipe(const std::string& case_text, double dt, const fs::path& output, const fs::path& resume_state = {})
      : simulation_(testing::settings_from(case_text)), dt_(dt) {
    simulation_.set_step_owned_by_coupler(true);
    const PipeModel& model = simulation_.model();
    if (resume_state.empty()) {
      writer_ = std::make_unique<ResultsWriter>(output, model);
    } else {
      restore_results_file(resume_state, output);
      writer_ = std::make_unique<ResultsWriter>(output, model, read_checkpoint_results_state(resume_state));
    }
    recorder_ = std::make_unique<RunRecorder>(simulation_, *writer_, dt);
    loop_ = CoupledLoopState::fresh(model.interface.nodes.size());
  }

  void resume(const fs::path& state_file, std::uint64_t step, double time) {
    read_coupled_checkpoint(state_file, step, time, simulation_, loop_, *recorder_);
    n_ = step;
    t_ = time;
  }

  // One coupling step; a checkpoint of its start into `checkpoint` if given.
  void step(const fs::path& checkpoint = {}) {
    if (!checkpoint.empty()) {
      fs::create_directories(checkpoint);
      files_ = write_coupled_checkpoint(checkpoint, n_, t_, simulation_, loop_, *recorder_, *writer_);
      checkpoint_time_ = t_;
    }
    complete_coupling_state(simulation_, *recorder_, loop_, n_);
    const std::vector<double> forces = soil_forces(simulation_.model().interface.nodes.size(), n_);
    shrank_ = advance_coupling_step(simulation_, *recorder_, loop_, forces.data(), n_, t_, dt_, subcycles);
    shrinks_ += shrank_ ? 1 : 0;
    t_ += dt_;
    ++n_;
  }

  void finish() {
    simulation_.complete_step();
    recorder_->record();
    recorder_->finish("end of run");
  }

  PipeSimulation& simulation() { return simulation_; }
  /// Whether the last step's stable step shrank (the coupler would be told),
  /// and how many steps' did.
  bool shrank() const { return shrank_; }
  int shrinks() const { return shrinks_; }
  std::uint64_t n() const { return n_; }
  const std::vector<fs::path>& checkpoint_files() const { return files_; }
  double checkpoint_time() const { return checkpoint_time_; }

 private:
  PipeSimulation simulation_;
  double dt_;
  std::unique_ptr<ResultsWriter> writer_;
  std::unique_ptr<RunRecorder> recorder_;
  CoupledLoopState loop_;
  double t_ = 0.0;
  std::uint64_t n_ = 0;
  std::vector<fs::path> files_;
  double checkpoint_time_ = 0.0;
  bool shrank_ = false;
  int shrinks_ = 0;
};

// What a step leaves that the next ones build on, after f_int(u_{n+1}).
struct StepRecord {
  std::vector<double> displacement, velocity;
  double pull_force, internal_energy, kinetic_energy, stable_step;
  bool shrank;
  bool operator==(const StepRecord& o) const {
    return displacement == o.displacement && velocity == o.velocity && pull_force == o.pull_force &&
           internal_energy == o.internal_energy && kinetic_energy == o.kinetic_energy &&
           stable_step == o.stable_step && shrank == o.shrank;
  }
};

StepRecord record_of(CoupledPipe& run) {
  // The record completes the step (as the next coupling step would at once).
  PipeSimulation& simulation = run.simulation();
  simulation.complete_step();
  const ExplicitSolver& s = simulation.solver();
  return {s.displacement(),     s.velocity(),          simulation.pull_force(),       s.energies().internal,
          s.energies().kinetic, simulation.last_stable_step(), run.shrank()};
}

// Every dataset's and attribute's bytes in an HDF5 file, by path
// ("/group/dataset", "/group@attribute").
class Contents {
 public:
  explicit Contents(const fs::path& path) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw std::runtime_error(path.string() + ": cannot open");
    add_attributes(file, "/");
    H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, &Contents::visit, this);
    H5Fclose(file);
  }
  const std::map<std::string, std::vector<char>>& items() const { return items_; }

 private:
  static herr_t visit(hid_t file, const char* name, const H5L_info_t*, void* self) {
    auto& contents = *static_cast<Contents*>(self);
    const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
    const std::string path = std::string("/") + name;
    if (H5Iget_type(object) == H5I_DATASET) {
      const hid_t type = H5Dget_type(object), space = H5Dget_space(object);
      std::vector<char> bytes(H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space)));
      if (!bytes.empty()) H5Dread(object, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      contents.items_[path] = bytes;
      H5Sclose(space);
      H5Tclose(type);
    }
    contents.add_attributes(object, path);
    H5Oclose(object);
    return 0;
  }
  static herr_t attribute(hid_t object, const char* name, const H5A_info_t*, void* self) {
    auto& contents = *static_cast<std::pair<Contents*, std::string>*>(self);
    const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
    const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
    std::vector<char> bytes(H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space)));
    H5Aread(a, type, bytes.data());
    contents.first->items_[contents.second + "@" + name] = bytes;
    H5Sclose(space);
    H5Tclose(type);
    H5Aclose(a);
    return 0;
  }
  void add_attributes(hid_t object, const std::string& path) {
    std::pair<Contents*, std::string> context{this, path};
    H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, &Contents::attribute, &context);
  }
  std::map<std::string, std::vector<char>> items_;
};

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// This process's folder of runs (ctest runs each test in a process of its
// own, possibly side by side), removed when the tests end.
fs::path process_folder() {
  return fs::temp_directory_path() / ("fdcosim_fe_checkpoint_" + std::to_string(::getpid()));
}
class RemoveProcessFolder : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(process_folder()); }
};
[[maybe_unused]] ::testing::Environment* const remove_process_folder =
    ::testing::AddGlobalTestEnvironment(new RemoveProcessFolder);

fs::path test_folder(const std::string& name) {
  const fs::path folder = process_folder() / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

void expect_resume_equals_run_left_alone(const std::string& material, const std::string& name,
                                         bool stable_step_shrinks = false) {
  const double dt = coupling_step(material);
  // The hold ends at 1.5 N: the initial forces are averaged over steps
  // 0.75 N to 1.5 N, across the checkpoint; the second profile is taken
  // once the pull has gone a third of the way it goes by 2N.
  const double hold = 1.5 * checkpoint_step * dt;
  const double profile = 0.5 * (end_step * dt - hold) / 3.0;
  const std::string case_text = pipe_case(material, hold, profile);
  const fs::path folder = test_folder(name);

  // The run left alone, which writes its checkpoint at N as well.
  std::vector<StepRecord> alone;
  int shrinks_before = 0;
  {
    CoupledPipe run(case_text, dt, folder / "alone");
    while (run.n() < end_step) {
      run.step(run.n() == checkpoint_step ? folder / "alone_checkpoint" : fs::path());
      if (run.n() > checkpoint_step) alone.push_back(record_of(run));
      if (run.n() == checkpoint_step) shrinks_before = run.shrinks();
    }
    if (stable_step_shrinks) {
      EXPECT_GT(shrinks_before, 0) << "the stable step fell before the checkpoint";
      EXPECT_GT(run.shrinks(), shrinks_before) << "the stable step fell after the checkpoint";
    }
    run.finish();
  }
  // The run cut off five steps past its checkpoint, its results file torn.
  const fs::path output = folder / "resumed";
  const fs::path checkpoint = folder / "checkpoint";
  std::vector<fs::path> files;
  double checkpoint_time = 0.0;
  {
    CoupledPipe run(case_text, dt, output);
    while (run.n() < checkpoint_step + 5) run.step(run.n() == checkpoint_step ? checkpoint : fs::path());
    files = run.checkpoint_files();
    checkpoint_time = run.checkpoint_time();
  }
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], checkpoint / checkpoint_state_file_name) << "the main file first";
  fs::resize_file(output / "fe.h5", fs::file_size(output / "fe.h5") / 2);

  CoupledPipe run(case_text, dt, output, files[0]);
  run.resume(files[0], checkpoint_step, checkpoint_time);
  for (std::size_t k = 0; run.n() < end_step; ++k) {
    run.step();
    ASSERT_TRUE(record_of(run) == alone[k]) << "coupling step " << run.n() - 1 << " differs";
  }
  run.finish();
  EXPECT_GT(run.simulation().pull_force(), 0.0) << "the pull has started";

  const Contents expected(folder / "alone" / "fe.h5"), found(output / "fe.h5");
  EXPECT_GT(expected.items().count("/interface/initial_forces"), 0u) << "the hold's forces were written";
  EXPECT_GT(expected.items().count("/profiles/0001@label"), 0u) << "a profile after the checkpoint";
  for (const auto& [path, bytes] : expected.items()) {
    const auto other = found.items().find(path);
    ASSERT_NE(other, found.items().end()) << path << " is missing from the resumed run's fe.h5";
    EXPECT_TRUE(other->second == bytes) << path << " differs";
  }
  EXPECT_EQ(expected.items().size(), found.items().size()) << "objects in fe.h5";
  EXPECT_EQ(text_of(folder / "alone" / "fe_summary.json"), text_of(output / "fe_summary.json"));
  EXPECT_EQ(text_of(folder / "alone" / "fe.xdmf"), text_of(output / "fe.xdmf"));
}

TEST(CoupledCheckpoint, LinearPipeWithIncompatibleModesResumesBitwise) {
  expect_resume_equals_run_left_alone(linear_material, "linear");
}

TEST(CoupledCheckpoint, KondnerPipeResumesBitwise) { expect_resume_equals_run_left_alone(kondner_material, "kondner"); }

TEST(CoupledCheckpoint, StiffeningPipeWhoseStableStepFallsResumesBitwise) {
  expect_resume_equals_run_left_alone(stiffening_material, "stiffening", /*stable_step_shrinks=*/true);
}

// A checkpoint of step 3 of the linear pipe, in `folder`/checkpoint.
std::vector<fs::path> checkpoint_of_step_3(const fs::path& folder, double dt) {
  CoupledPipe run(pipe_case(linear_material, 0.0, 0.0), dt, folder / "out");
  while (run.n() < 3) run.step();
  run.step(folder / "checkpoint");
  return run.checkpoint_files();
}

std::string resume_error(const std::string& case_text, double dt, const fs::path& state_file, std::uint64_t step,
                         double time) {
  PipeSimulation simulation(testing::settings_from(case_text));
  ResultsWriter writer(state_file.parent_path().parent_path() / "other", simulation.model());
  RunRecorder recorder(simulation, writer, dt);
  CoupledLoopState loop = CoupledLoopState::fresh(simulation.model().interface.nodes.size());
  try {
    read_coupled_checkpoint(state_file, step, time, simulation, loop, recorder);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "(accepted)";
}

TEST(CoupledCheckpoint, RefusesAPartOfAnotherFormatVersion) {
  const double dt = coupling_step(linear_material);
  const fs::path state = checkpoint_of_step_3(test_folder("format"), dt)[0];
  common::Hdf5File(state, common::Hdf5File::Mode::append).set_attribute("/", "format", std::int64_t(99));
  const std::string error = resume_error(pipe_case(linear_material, 0.0, 0.0), dt, state, 3, 3 * dt);
  EXPECT_NE(error.find(state.string()), std::string::npos) << error;
  EXPECT_NE(error.find("format 99, expected format 1"), std::string::npos) << error;
}

TEST(CoupledCheckpoint, RefusesATruncatedPart) {
  const double dt = coupling_step(linear_material);
  const fs::path state = checkpoint_of_step_3(test_folder("truncated"), dt)[0];
  fs::resize_file(state, fs::file_size(state) / 2);
  const std::string error = resume_error(pipe_case(linear_material, 0.0, 0.0), dt, state, 3, 3 * dt);
  EXPECT_NE(error.find(state.string()), std::string::npos) << error;
  EXPECT_NE(error.find("cannot be read"), std::string::npos) << error;
}

TEST(CoupledCheckpoint, RefusesAPartOfAnotherModelOrStep) {
  const double dt = coupling_step(linear_material);
  const fs::path state = checkpoint_of_step_3(test_folder("model"), dt)[0];
  // The time of step 3 as the loop accumulated it.
  const double time = dt + dt + dt;
  const std::string mesh = resume_error(pipe_case(linear_material, 0.0, 0.0, 12), dt, state, 3, time);
  EXPECT_NE(mesh.find(state.string()), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("n_nodes is 96 in the checkpoint, 144 in this case"), std::string::npos) << mesh;
  const std::string material = resume_error(pipe_case(kondner_material, 0.0, 0.0), dt, state, 3, time);
  EXPECT_NE(material.find("material is linear_elastic"), std::string::npos) << material;
  const std::string step = resume_error(pipe_case(linear_material, 0.0, 0.0), dt, state, 4, time);
  EXPECT_NE(step.find("of step 3"), std::string::npos) << step;
  EXPECT_NE(step.find("expected step 4"), std::string::npos) << step;
  EXPECT_EQ(resume_error(pipe_case(linear_material, 0.0, 0.0), dt, state, 3, time), "(accepted)");
}

TEST(CoupledCheckpoint, AStateFileThatCannotBeWrittenFailsNamingItAndTheReason) {
  const double dt = coupling_step(linear_material);
  const fs::path folder = test_folder("unwritable");
  // A directory where the state file's partial name goes: the HDF5 file
  // cannot be created there.
  const fs::path checkpoint = folder / "checkpoint";
  fs::create_directories(checkpoint / (std::string(checkpoint_state_file_name) + ".partial"));
  CoupledPipe run(pipe_case(linear_material, 0.0, 0.0), dt, folder / "out");
  run.step();
  try {
    run.step(checkpoint);
    FAIL() << "the checkpoint was written";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find((checkpoint / checkpoint_state_file_name).string()), std::string::npos) << message;
    EXPECT_NE(message.find("Is a directory"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(checkpoint / checkpoint_state_file_name));
}

}  // namespace
}  // namespace fdcosim::fe
