// fdcosim-dem --check / --case: parses the command line and hands the case
// to the scene its [dem] scene names (scene.hpp), to check, to make a stage,
// to run alone or to run as a participant of the coupler.
#include "case_modes.hpp"

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/dem/engine/communicator.hpp"
#include "fdcosim/dem/scenes/scene.hpp"

#include <functional>
#include <iostream>
#include <map>
#include <stdexcept>

namespace fdcosim::dem::app {

namespace {

struct CaseArguments {
  std::string case_path;
  std::string out;
  std::string endpoint;
  std::string stage;                           // --stage NAME: make that stage of a staged case
  std::map<std::string, std::string> stage_dirs;  // --stage-dir NAME=DIR: stages made before
  bool check = false;
};

CaseArguments parse(const std::vector<std::string>& args) {
  CaseArguments a;
  for (std::size_t k = 0; k < args.size(); ++k) {
    auto value = [&]() -> std::string {
      if (k + 1 >= args.size()) throw std::invalid_argument(args[k] + " needs a value");
      return args[++k];
    };
    if (args[k] == "--case") a.case_path = value();
    else if (args[k] == "--check") { a.check = true; a.case_path = value(); }
    else if (args[k] == "--out") a.out = value();
    else if (args[k] == "--endpoint") a.endpoint = value();
    else if (args[k] == "--stage") a.stage = value();
    else if (args[k] == "--stage-dir") {
      const std::string pair = value();
      const auto eq = pair.find('=');
      if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--stage-dir needs NAME=DIR, got '" + pair + "'");
      a.stage_dirs[pair.substr(0, eq)] = pair.substr(eq + 1);
    }
    else throw std::invalid_argument("unknown argument '" + args[k] + "' (see --help)");
  }
  if (a.case_path.empty()) throw std::invalid_argument("no CASE given");
  return a;
}

std::filesystem::path output_dir(const casefile::CaseFile& file, const std::string& out) {
  if (!out.empty()) return out;
  const auto section = file.root().optional_section("output");
  const std::string name =
      file.root().optional_section("case") ? file.root().section("case").text("name", "case", {}, "case name")
                                           : std::string("case");
  return section ? section->text("dir", "results/" + name, {}, "results folder") : "results/" + name;
}

// What is not distributed yet (a stage, a scene run alone: dem_solver/README.md,
// "Several MPI ranks") runs on rank 0 alone, the others waiting for it, so
// that N ranks never write the same files; its outcome is every rank's.
int on_rank_zero(const std::function<int()>& work) {
  Communicator& world = Communicator::world();
  if (!world.distributed()) return work();
  std::cout << "fdcosim-dem: this part is not distributed: rank 0 runs it, the other " << world.size() - 1
            << " rank(s) wait" << std::endl;
  std::string error;
  int code = 0;
  if (world.rank() == 0) {
    try {
      code = work();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  world.throw_together(error);
  world.broadcast(&code, sizeof code, 0);
  return code;
}

}  // namespace

int run_case(const std::vector<std::string>& args) {
  const CaseArguments a = parse(args);
  const casefile::CaseFile file = casefile::CaseFile::load(a.case_path);
  const Scene& scene = scene_of(file);
  if (a.check) {
    scene.check(file);
    std::cout << "fdcosim-dem: [dem] of " << file.file().string() << " is valid (scene " << scene.name() << ")\n";
    return 0;
  }
  const std::filesystem::path out = output_dir(file, a.out);
  // A staged case (the launcher's stage pipeline) makes each stage first.
  if (!a.stage.empty()) {
    if (scene.distributed_stages()) {
      scene.make_stage(file, a.stage, out);
      return 0;
    }
    return on_rank_zero([&] {
      scene.make_stage(file, a.stage, out);
      return 0;
    });
  }
  if (!a.endpoint.empty()) {
    CoupledRunInputs inputs{a.endpoint, {}};
    for (const auto& [name, dir] : a.stage_dirs) inputs.stage_dirs[name] = dir;
    return scene.run_coupled(file, inputs, out);
  }
  return on_rank_zero([&] { return scene.run_alone(file, out); });
}

}  // namespace fdcosim::dem::app
