// The DEM's part of a coupled pull-out checkpoint (pullout_checkpoint.hpp),
// without a coupler: a small coupled soil under a servo top wall, with side
// and front walls that hold their stress once the pull starts and a front
// wall with an opening, is driven by a prescribed pipe motion (held, then
// pulled along x) through the loop's own bookkeeping (PulloutSoilRun: the
// series, the snapshots, the soil stress summary).
//
// Behaviour checked: a run resumed from the part written at the start of
// step N, into the output folder the interrupted run left (its rows and
// snapshots past N included), returns the same vertex forces at every step
// to 2N and ends with the same soil and the same output files as the run
// left alone (which wrote its part at N too), both before and after the pull
// starts (the walls' servo modes change there). Tolerance: none, bit for
// bit (the HDF5 files' every dataset and attribute; their bytes hold the
// wall-clock time of writing). Both runs compute from the same arrays with the same operations in
// the same order at the same thread count (state_io.hpp: the saving run
// rebuilds its neighbour list at its next step and the loaded run at once,
// from the same particle order), so any difference is something the part
// left out, not round-off.
//
// The same through the scene's coupled loop (pullout_scene.cpp) against a
// stand-in coupler that asks for the checkpoint and resumes from it with
// the protocol's messages.
//
// Also: a part of another format version, a truncated part, a part of
// another step and a model with another number of grains are refused,
// naming the file and what differs; a part that cannot be written names
// itself and the reason.
#include "fdcosim/dem/scenes/pullout_checkpoint.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"
#include "fdcosim/dem/io/particle_io.hpp"
#include "fdcosim/dem/scenes/box_scenes.hpp"
#include "fdcosim/dem/scenes/scene.hpp"
#include "fdcosim/protocol/messages.hpp"
#include "dem_test_scenes.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <filesystem>
#include <future>
#include <iterator>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::dem {
namespace {

const char* kCase = R"(
[case]
name = "checkpoint"
participants = ["fe", "dem"]
[dem]
scene = "pullout"
threads = 1
[dem.soil]
psd = [[0.007, 0.0], [0.009, 100.0]]
[dem.box]
size = [0.08, 0.07, 0.07]
surcharge = 5.6e3
[dem.pipe]
radius = 0.012
centre = [0.035, 0.035]
n_around = 16
n_along = 6
[dem.pull]
side_walls = "stress"
front_wall = "stress"
front_opening_radius = 0.014
[dem.output]
record_interval = 1e-4
snapshots_at = [0.001, 0.004]
)";

// About 5.6 us a step: a pull of 0.5 m/s reaches 1 mm (snapshots_at) near
// step 1360 and 4 mm near step 2430.
constexpr std::uint64_t kSteps = 3000;     // 2N
constexpr std::uint64_t kPullStep = 1000;  // the pipe moves from this step on
constexpr double kPullSpeed = 0.5;         // m/s

SceneSettings settings() { return read_scene_settings(casefile::CaseFile::parse(kCase, "checkpoint.toml")); }

// A loose cloud of grains around the pipe at radii that do not overlap,
// given random velocities (fixed seed) in the soil: they collide with each
// other, the walls and the pipe from the start, so that every kind of
// contact and history is in play.
Packing packing(const SceneSettings& s) {
  CloudSettings cloud;
  cloud.box = s.box;
  cloud.pipe = s.pipe_region();
  cloud.porosity = 0.55;
  cloud.radius_scale = 0.9;
  cloud.seed = 4;
  Packing p = make_cloud(ParticleSizeDistribution(s.psd), cloud);
  for (double& r : p.radii) r *= cloud.radius_scale;
  return p;
}

struct Surface {
  std::vector<std::int64_t> triangles;
  std::vector<double> reference;  // 3V vertex coordinates
};

Surface pipe_surface(const SceneSettings& s) {
  const TriangleSurface cylinder = make_cylinder_surface("pipe", s.pipe_region().start, Vec3::UnitX(),
                                                         s.pipe_region().length, s.pipe_radius, 16, 6, 0);
  Surface surface;
  for (const auto& t : cylinder.triangles()) surface.triangles.insert(surface.triangles.end(), t.begin(), t.end());
  for (const Vec3& x : cylinder.positions()) surface.reference.insert(surface.reference.end(), {x.x(), x.y(), x.z()});
  return surface;
}

// The pipe's vertices at the start of step n (3V positions and velocities):
// held until kPullStep, then pulled along x at kPullSpeed.
void pipe_motion(const Surface& surface, std::uint64_t n, double dt, std::vector<double>& x, std::vector<double>& v) {
  const double u = n < kPullStep ? 0.0 : kPullSpeed * dt * double(n - kPullStep);
  for (std::size_t k = 0; k < x.size(); ++k) {
    x[k] = surface.reference[k] + (k % 3 == 0 ? u : 0.0);
    v[k] = k % 3 == 0 && n >= kPullStep ? kPullSpeed : 0.0;
  }
}

// One run of the soil's side of the coupled loop (pullout_scene.cpp) in a
// results folder, the pipe's motion prescribed.
struct SoilRun {
  SceneSettings s = settings();
  CoupledSoil soil;
  Surface surface;
  std::unique_ptr<PulloutSoilRun> run;
  double dt = 0.0;

  SoilRun(const Packing& grains, const std::filesystem::path& results) : soil(s, grains), surface(pipe_surface(s)) {
    std::mt19937_64 random(5);
    std::uniform_real_distribution<double> speed(-1.0, 1.0);
    for (Vec3& v : soil.simulation().particles().velocity) v = Vec3(speed(random), speed(random), speed(random));
    soil.attach_interface(surface.triangles, surface.reference);
    dt = soil.stable_timestep();
    soil.set_timestep(dt);
    run = std::make_unique<PulloutSoilRun>(s, soil, surface.reference, results, dt);
  }

  // Steps first..last-1; a checkpoint into `checkpoint_dir` at the start of
  // step `checkpoint_step`. Returns each step's vertex forces.
  std::map<std::uint64_t, std::vector<double>> steps(std::uint64_t first, std::uint64_t last, double& t,
                                                     std::uint64_t checkpoint_step = kSteps,
                                                     const std::filesystem::path& checkpoint_dir = {}) {
    std::map<std::uint64_t, std::vector<double>> forces;
    std::vector<double> x(surface.reference.size()), v(surface.reference.size(), 0.0);
    for (std::uint64_t n = first; n < last; ++n) {
      if (n == checkpoint_step) {
        const auto files = write_pullout_checkpoint(checkpoint_dir, n, t, *run);
        EXPECT_EQ(files.size(), 1u);
      }
      soil.set_timestep(dt);
      soil.prepare_step();
      pipe_motion(surface, n, dt, x, v);
      forces[n] = soil.step(x.data(), v.data());
      t += dt;
      run->after_step(n, t, x.data(), kSteps);
    }
    return forces;
  }
};

// An HDF5 file's content: per object path its attributes' and (datasets)
// its values' bytes and shape. HDF5 stamps each object with the wall-clock
// time of its writing, so two files of the same content differ in bytes.
class Hdf5Content {
 public:
  explicit Hdf5Content(const std::filesystem::path& path) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw std::runtime_error(path.string() + ": cannot open");
    add_attributes(file, "/");
    H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, &Hdf5Content::visit, this);
    H5Fclose(file);
  }
  std::map<std::string, std::string> objects;

 private:
  static std::string bytes_of_attribute(hid_t attribute) {
    const hid_t type = H5Aget_type(attribute), space = H5Aget_space(attribute);
    std::string bytes(H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space)), '\0');
    H5Aread(attribute, type, bytes.data());
    H5Sclose(space);
    H5Tclose(type);
    return bytes;
  }
  static herr_t add_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
    const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
    static_cast<std::string*>(data)->append(std::string("@") + name + "=" + bytes_of_attribute(attribute) + ";");
    H5Aclose(attribute);
    return 0;
  }
  void add_attributes(hid_t object, const std::string& path) {
    std::string text;
    hsize_t index = 0;
    H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, &Hdf5Content::add_attribute, &text);
    objects[path] += text;
  }
  static herr_t visit(hid_t file, const char* name, const H5L_info_t*, void* data) {
    auto& self = *static_cast<Hdf5Content*>(data);
    const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
    self.add_attributes(object, name);
    if (H5Iget_type(object) == H5I_DATASET) {
      const hid_t type = H5Dget_type(object), space = H5Dget_space(object);
      const int rank = H5Sget_simple_extent_ndims(space);
      std::vector<hsize_t> dims(std::size_t(std::max(rank, 0)));
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      std::string shape;
      for (const hsize_t d : dims) shape += std::to_string(d) + "x";
      std::string values(H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space)), '\0');
      if (!values.empty()) H5Dread(object, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
      self.objects[name] += "shape " + shape + " values " + values;
      H5Sclose(space);
      H5Tclose(type);
    }
    H5Oclose(object);
    return 0;
  }
};

// A folder's files: the bytes of each, the content of each HDF5 file.
std::map<std::string, std::map<std::string, std::string>> files_of(const std::filesystem::path& folder) {
  std::map<std::string, std::map<std::string, std::string>> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = std::filesystem::relative(entry.path(), folder).string();
    if (entry.path().extension() == ".h5") files[name] = Hdf5Content(entry.path()).objects;
    else files[name] = {{"bytes", testing::read_text(entry.path())}};
  }
  return files;
}

void expect_same_folders(const std::filesystem::path& expected_folder, const std::filesystem::path& found_folder) {
  const auto expected = files_of(expected_folder), found = files_of(found_folder);
  std::vector<std::string> expected_names, found_names;
  for (const auto& [name, content] : expected) expected_names.push_back(name);
  for (const auto& [name, content] : found) found_names.push_back(name);
  ASSERT_EQ(found_names, expected_names);
  for (const auto& [name, content] : expected) {
    ASSERT_FALSE(content.empty()) << name;
    for (const auto& [object, bytes] : content)
      EXPECT_TRUE(found.at(name).count(object) && found.at(name).at(object) == bytes)
          << name << ": " << object << " differs";
    EXPECT_EQ(found.at(name).size(), content.size()) << name;
  }
}

void expect_resume_identical(std::uint64_t checkpoint_step) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_" + std::to_string(checkpoint_step));
  const auto alone = root / "alone", resumed = root / "resumed", checkpoint = root / "checkpoint";
  std::filesystem::create_directories(checkpoint);
  const SceneSettings s = settings();
  const Packing grains = packing(s);

  SoilRun reference(grains, alone);
  double t = 0.0, t_checkpoint = 0.0;
  std::map<std::uint64_t, std::vector<double>> forces = reference.steps(0, checkpoint_step, t);
  t_checkpoint = t;
  const auto later = reference.steps(checkpoint_step, kSteps, t, checkpoint_step, checkpoint);
  forces.insert(later.begin(), later.end());
  ASSERT_GT(reference.soil.interface().n_contacts(), 0u);
  ASSERT_EQ(reference.run->snapshots().n_frames(), 4u) << "first step, pull start, 1 mm, 4 mm";
  ASSERT_TRUE(reference.run->loop().walls_held);
  // The interrupted run's folder: everything it wrote past the checkpoint
  // (rows, snapshots, even the files of its end) is there when it resumes.
  std::filesystem::copy(alone, resumed, std::filesystem::copy_options::recursive);
  reference.run->finish();

  SoilRun again(grains, resumed);
  read_pullout_checkpoint(checkpoint / kPulloutCheckpointFile, checkpoint_step, t_checkpoint, *again.run);
  double t_again = t_checkpoint;
  const auto resumed_forces = again.steps(checkpoint_step, kSteps, t_again);
  for (const auto& [n, f] : resumed_forces) ASSERT_EQ(f, forces.at(n)) << "vertex forces of step " << n;
  EXPECT_EQ(t_again, t);
  again.run->finish();

  const ParticleStore& p = reference.soil.simulation().particles();
  const ParticleStore& q = again.soil.simulation().particles();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.id[i], q.id[i]) << "slot " << i;
    ASSERT_EQ(p.position[i], q.position[i]) << "grain " << p.id[i];
    ASSERT_EQ(p.velocity[i], q.velocity[i]) << "grain " << p.id[i];
    ASSERT_EQ(p.angular_velocity[i], q.angular_velocity[i]) << "grain " << p.id[i];
  }
  EXPECT_EQ(reference.soil.simulation().energy().balance_error(), again.soil.simulation().energy().balance_error());
  EXPECT_EQ(reference.soil.box().wall(3).point(), again.soil.box().wall(3).point());
  EXPECT_EQ(reference.soil.box().wall(2).point(), again.soil.box().wall(2).point());

  expect_same_folders(alone, resumed);
  std::filesystem::remove_all(root);
}

TEST(PulloutCheckpoint, AResumedRunEndsAsTheRunLeftAloneBeforeThePullStarts) { expect_resume_identical(700); }

// Past the pull start and the 1 mm snapshot, before the 4 mm one.
TEST(PulloutCheckpoint, AResumedRunEndsAsTheRunLeftAloneAfterThePullStarted) { expect_resume_identical(1800); }

// A part of the run at step 40, written into `folder`.
std::filesystem::path part_of_step_40(const std::filesystem::path& folder, const Packing& grains, double& t) {
  SoilRun run(grains, folder / "results");
  std::filesystem::create_directories(folder / "checkpoint");
  t = 0.0;
  run.steps(0, 41, t, 40, folder / "checkpoint");
  t = 0.0;
  for (int n = 0; n < 40; ++n) t += run.dt;
  return folder / "checkpoint" / kPulloutCheckpointFile;
}

std::string message_of_resume(const std::filesystem::path& part, const Packing& grains,
                              const std::filesystem::path& results, std::uint64_t step, double t) {
  SoilRun run(grains, results);
  try {
    read_pullout_checkpoint(part, step, t, *run.run);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

// A part that cannot be written (here: its folder is gone; a full disk
// shows the same way) stops the run with the file and the reason, and
// leaves no partial file behind.
TEST(PulloutCheckpoint, AFailedWriteNamesThePartAndTheReason) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_write");
  SoilRun run(packing(settings()), root / "results");
  double t = 0.0;
  run.steps(0, 5, t);
  const auto missing = root / "no_such_folder";
  try {
    write_pullout_checkpoint(missing, 5, t, *run.run);
    FAIL() << "a part was written into a missing folder";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find((missing / kPulloutCheckpointFile).string() + " of step 5 could not be written: "),
              std::string::npos)
        << message;
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
  std::filesystem::remove_all(root);
}

TEST(PulloutCheckpoint, APartOfAnotherFormatIsRefusedNamingIt) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_format");
  const Packing grains = packing(settings());
  double t = 0.0;
  const auto part = part_of_step_40(root, grains, t);
  ASSERT_EQ(message_of_resume(part, grains, root / "results", 40, t), "");  // as written, it resumes
  {
    Hdf5File file(part, Hdf5File::Mode::append);
    file.set_attribute("/checkpoint", "format", std::int64_t(kPulloutCheckpointFormat + 1));
  }
  const std::string message = message_of_resume(part, grains, root / "results", 40, t);
  EXPECT_NE(message.find(part.string()), std::string::npos) << message;
  EXPECT_NE(message.find("/checkpoint@format is " + std::to_string(kPulloutCheckpointFormat + 1)), std::string::npos)
      << message;
  EXPECT_NE(message.find("reads " + std::to_string(kPulloutCheckpointFormat)), std::string::npos) << message;
  std::filesystem::remove_all(root);
}

TEST(PulloutCheckpoint, ATruncatedPartIsRefused) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_truncated");
  const Packing grains = packing(settings());
  double t = 0.0;
  const auto part = part_of_step_40(root, grains, t);
  std::filesystem::resize_file(part, std::filesystem::file_size(part) / 2);
  const std::string message = message_of_resume(part, grains, root / "results", 40, t);
  EXPECT_NE(message.find(part.string()), std::string::npos) << message;
  EXPECT_NE(message.find("cannot be read"), std::string::npos) << message;
  std::filesystem::remove_all(root);
}

TEST(PulloutCheckpoint, APartOfAnotherStepOrModelIsRefused) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_model");
  Packing grains = packing(settings());
  double t = 0.0;
  const auto part = part_of_step_40(root, grains, t);
  const std::string step = message_of_resume(part, grains, root / "results", 41, t);
  EXPECT_NE(step.find("/checkpoint@step is 40, the resume is at step 41"), std::string::npos) << step;
  const std::size_t n = grains.size();
  grains.positions.pop_back();
  grains.radii.pop_back();
  const std::string model = message_of_resume(part, grains, root / "results", 40, t);
  EXPECT_NE(model.find("holds " + std::to_string(n) + " grains, the model built from the case's packing " +
                       std::to_string(n - 1)),
            std::string::npos)
      << model;
  std::filesystem::remove_all(root);
}

// ---- the scene's coupled loop against a stand-in coupler --------------------

// The coupler's side of the protocol for one DEM peer: a ROUTER that sends
// START, the pipe's positions step by step and a checkpoint request, and
// collects the forces and the checkpoint's part.
class StandInCoupler {
 public:
  explicit StandInCoupler(const std::string& endpoint) : socket_(context_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::rcvtimeo, 60000);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind(endpoint);
  }
  protocol::InMessage receive() {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(socket_, std::back_inserter(parts)))
      throw std::runtime_error("stand-in coupler: no message from the DEM for 60 s");
    peer_ = parts.front().to_string();
    parts.erase(parts.begin());
    return protocol::decode_message(std::move(parts));
  }
  void send(const protocol::OutMessage& message) { protocol::send_message(socket_, message, &peer_); }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string peer_;
};

struct CoupledRun {
  std::map<std::uint64_t, std::vector<double>> forces;
  std::vector<std::string> part_files;  // the DEM's checkpoint_written, in order
  double checkpoint_time = 0.0;
};

struct Resume {
  std::uint64_t step = 0;
  double time = 0.0;
  std::string file;  // empty: a fresh run
};

// The pull-out scene in a thread of the test, coupled to the stand-in for
// `n_steps` steps (from resume.step), a checkpoint asked for at the start of
// `checkpoint_step` (0: none) into `checkpoint_dir`.
CoupledRun run_scene(const std::string& case_text, const std::filesystem::path& results, std::uint64_t n_steps,
                     std::uint64_t checkpoint_step, const std::filesystem::path& checkpoint_dir,
                     const Resume& resume = {}) {
  // The ipc socket's file beside the results folder (the test's folder is removed at its end).
  const std::string endpoint = "ipc://" + results.string() + ".ipc";
  StandInCoupler coupler(endpoint);
  const casefile::CaseFile file = casefile::CaseFile::parse(case_text, "coupled.toml");
  std::future<int> dem = std::async(std::launch::async, [&] {
    return scene_of(file).run_coupled(file, CoupledRunInputs{endpoint, {}}, results / "unused");
  });
  CoupledRun outcome;
  try {
    const protocol::Hello hello = protocol::parse_hello(coupler.receive());
    const Surface surface = pipe_surface(read_scene_settings(file));
    protocol::StartInfo start;
    start.dt = hello.stable_dt;
    start.n_steps = n_steps;
    start.end_time = double(n_steps) * start.dt;
    start.timeout = 30.0;
    start.n_vertices = surface.reference.size() / 3;
    start.output_dir = results.string();
    start.triangles = surface.triangles;
    start.vertex_coordinates = surface.reference;
    start.resume_step = resume.step;
    start.resume_time = resume.time;
    start.resume_file = resume.file;
    coupler.send(protocol::make_start(start));
    double t = resume.time;
    std::vector<double> x(surface.reference.size()), v(surface.reference.size());
    for (std::uint64_t n = resume.step; n < n_steps; ++n) {
      if (n + protocol::checkpoint_lead == checkpoint_step)
        coupler.send(protocol::make_checkpoint_request({checkpoint_step, checkpoint_dir.string()}, t));
      pipe_motion(surface, n, start.dt, x, v);
      coupler.send(protocol::make_positions(protocol::Role::coupler, n, t, protocol::OutFrame::float64_copy(x),
                                            protocol::OutFrame::float64_copy(v)));
      while (true) {
        const protocol::InMessage message = coupler.receive();
        if (message.header.type == protocol::MessageType::checkpoint_written) {
          for (const auto& f : protocol::parse_checkpoint_written(message).files) outcome.part_files.push_back(f.name);
          outcome.checkpoint_time = message.header.time;
          continue;
        }
        if (message.header.type == protocol::MessageType::error)
          throw std::runtime_error("the DEM failed: " + protocol::parse_text(message));
        if (message.header.type != protocol::MessageType::forces)
          throw std::runtime_error("unexpected " + protocol::to_string(message.header.type) + " from the DEM");
        const auto forces = protocol::parse_forces(message);
        outcome.forces[n].assign(forces.data(), forces.data() + forces.size());
        break;
      }
      t += start.dt;
    }
    EXPECT_EQ(coupler.receive().header.type, protocol::MessageType::done);
  } catch (...) {
    dem.wait();
    throw;
  }
  EXPECT_EQ(dem.get(), 0);
  return outcome;
}

TEST(PulloutCheckpoint, TheCoupledLoopWritesItsPartWhenAskedAndResumesFromIt) {
  const auto root = testing::fresh_temp_dir("pullout_checkpoint_loop");
  const auto alone = root / "alone", resumed = root / "resumed", checkpoint = root / "checkpoint";
  std::filesystem::create_directories(checkpoint);
  // The grains a little closer than in the library test (they start at
  // rest here): 0.93 of their radii, overlapping by up to 0.07 of the
  // larger one's radius, so that the first steps push them apart.
  const SceneSettings s = settings();
  Packing grains = packing(s);
  for (double& r : grains.radii) r *= 0.93 / 0.9;
  write_packing_csv(grains, root / "packing.csv");
  std::string case_text = kCase;
  case_text.replace(case_text.find("[dem.pull]\n"), 11, "[dem.pull]\noverlap_limit = 0.3\n");
  case_text += "[dem.packing]\nfile = \"" + (root / "packing.csv").string() + "\"\n";
  constexpr std::uint64_t kCheckpointStep = 1200;

  const CoupledRun reference = run_scene(case_text, alone, kSteps, kCheckpointStep, checkpoint);
  ASSERT_EQ(reference.part_files, std::vector<std::string>{kPulloutCheckpointFile});
  ASSERT_TRUE(std::filesystem::exists(checkpoint / kPulloutCheckpointFile));
  double nonzero = 0.0;
  for (const auto& [n, f] : reference.forces)
    for (const double value : f) nonzero += std::abs(value);
  ASSERT_GT(nonzero, 0.0) << "the grains never touched the pipe";
  std::filesystem::copy(alone, resumed, std::filesystem::copy_options::recursive);

  const CoupledRun again = run_scene(case_text, resumed, kSteps, 0, {},
                                     {kCheckpointStep, reference.checkpoint_time,
                                      (checkpoint / kPulloutCheckpointFile).string()});
  ASSERT_EQ(again.forces.size(), kSteps - kCheckpointStep);
  for (const auto& [n, f] : again.forces) ASSERT_EQ(f, reference.forces.at(n)) << "vertex forces of step " << n;
  expect_same_folders(alone, resumed);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace fdcosim::dem
