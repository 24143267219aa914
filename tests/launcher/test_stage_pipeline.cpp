// Stages of a scene are redone only when an input that decides them changed
// (a later run reuses a saved stage whose inputs are unchanged, and says
// so), and a failed stage is never kept.
// The solver's part of the key is the format version it declares for the
// stage (`--stage-version NAME`), not its bytes: a rebuilt DEM reuses the
// 11-17 minute packing of the full case unless it declares a new version.
#include "fdcosim/launcher/stage_pipeline.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace fdcosim;
using namespace fdcosim::launcher;
namespace fs = std::filesystem;

namespace {

const char* const base_case = R"(
[case]
name = "staged"
participants = ["fe", "dem"]
stages = ["packing", "settle"]

[stages.packing]
solver = "dem"
keyed_on = ["dem.soil", "dem.box"]

[stages.settle]
solver = "dem"
keyed_on = ["dem.servo"]

[dem.soil]
friction_angle = 45.0
[dem.box]
size = [1.0, 0.5, 0.5]
[dem.servo]
target_stress = 5600.0
[dem.pull]
speed = 0.01
)";

struct Fixture {
  fs::path dir = fs::temp_directory_path() /
                 ("fdcosim_stage_pipeline_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::path solver = dir / "fdcosim-dem";
  std::vector<std::string> runs;  // "stage args..." of every stage actually run
  int fail_stage_status = 0;

  Fixture() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    build_solver("build 1", "1");
  }

  /// A stand-in solver: a script that, like fdcosim-dem, answers
  /// `--stage-version NAME` with `version` (its other bytes: `build`).
  void build_solver(const std::string& build, const std::string& version) {
    fs::remove(solver);
    std::ofstream(solver) << "#!/bin/sh\n# " << build << "\n"
                          << "[ \"$1\" = --stage-version ] && { echo " << version << "; exit 0; }\nexit 2\n";
    fs::permissions(solver, fs::perms::owner_all);
  }
  ~Fixture() { fs::remove_all(dir); }

  PreparedStages prepare(const std::string& text, std::string* log_out = nullptr, bool fresh = false) {
    const auto file = casefile::CaseFile::parse(text, "case.toml");
    const auto plans = read_stage_plans(file.root());
    std::ostringstream log;
    const auto run = [&](const StagePlan& plan, const std::vector<std::string>& args, const fs::path& folder) {
      std::string line = plan.name;
      for (const auto& a : args) line += " " + a;
      runs.push_back(line);
      std::ofstream(folder / "state.h5") << "state of " << plan.name;
      return plan.name == "settle" ? fail_stage_status : 0;
    };
    const auto version_of = [&](const StagePlan& plan) { return declared_stage_version(solver, plan.name); };
    auto prepared = prepare_stages(file, plans, StageCache(dir / "cache"), version_of, run, fresh, log);
    if (log_out) *log_out = log.str();
    return prepared;
  }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

}  // namespace

TEST(StagePipeline, RunsEachStageOnceThenReusesIt) {
  Fixture f;
  auto first = f.prepare(base_case);
  ASSERT_EQ(first.status, 0);
  ASSERT_EQ(f.runs.size(), 2u);
  // The second stage is told where the first one is.
  EXPECT_NE(f.runs[1].find("--stage-dir packing="), std::string::npos) << f.runs[1];
  ASSERT_EQ(first.solver_args.size(), 4u);
  EXPECT_TRUE(fs::is_regular_file(first.solver_args[1].substr(std::string("packing=").size()) + "/state.h5"));

  std::string log;
  auto second = f.prepare(base_case, &log);
  EXPECT_EQ(f.runs.size(), 2u) << "nothing changed: no stage may run again";
  EXPECT_EQ(second.solver_args, first.solver_args);
  EXPECT_NE(log.find("stage packing: reusing"), std::string::npos) << log;
  EXPECT_NE(log.find("inputs unchanged"), std::string::npos) << log;
}

TEST(StagePipeline, ASectionOutsideTheKeyDoesNotInvalidate) {
  Fixture f;
  f.prepare(base_case);
  f.prepare(replaced(base_case, "speed = 0.01", "speed = 0.02"));
  EXPECT_EQ(f.runs.size(), 2u) << "the pull speed decides neither the packing nor the settling";
}

TEST(StagePipeline, AChangedInputRedoesThatStageAndEveryLaterOne) {
  Fixture f;
  f.prepare(base_case);
  f.prepare(replaced(base_case, "friction_angle = 45.0", "friction_angle = 40.0"));
  ASSERT_EQ(f.runs.size(), 4u);
  EXPECT_EQ(f.runs[2].rfind("packing", 0), 0u);
  EXPECT_EQ(f.runs[3].rfind("settle", 0), 0u) << "settle starts from the packing: it must be redone too";

  // Only the later stage's input changed: the packing is reused.
  f.prepare(replaced(replaced(base_case, "friction_angle = 45.0", "friction_angle = 40.0"), "5600.0", "6000.0"));
  ASSERT_EQ(f.runs.size(), 5u);
  EXPECT_EQ(f.runs[4].rfind("settle", 0), 0u);
}

TEST(StagePipeline, TheDeclaredVersionDecidesReuseNotTheSolversBytes) {
  Fixture f;
  f.prepare(base_case);
  std::string log;
  f.build_solver("build 2, other bytes", "1");
  f.prepare(base_case, &log);
  EXPECT_EQ(f.runs.size(), 2u) << "a rebuild that keeps the stage version must not redo the packing";
  EXPECT_NE(log.find("fdcosim-dem stage version 1"), std::string::npos) << log;

  f.build_solver("build 3", "2");
  f.prepare(base_case, &log);
  ASSERT_EQ(f.runs.size(), 4u) << "a new packing format: both stages are made again";
  EXPECT_NE(log.find("stage version 2"), std::string::npos) << log;
  f.build_solver("build 4", "1");
  f.prepare(base_case);
  EXPECT_EQ(f.runs.size(), 4u) << "back to version 1: its stages are still saved";
}

TEST(StagePipeline, ASolverThatDeclaresNoVersionIsNamed) {
  Fixture f;
  std::ofstream(f.solver) << "#!/bin/sh\necho \"fdcosim-dem: unknown mode '$1' (see --help)\" >&2\nexit 2\n";
  try {
    f.prepare(base_case);
    FAIL() << "a solver without --stage-version cannot key its stage";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("fdcosim-dem --stage-version packing failed (exit 2)"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown mode '--stage-version'"), std::string::npos) << what;
  }
  EXPECT_TRUE(f.runs.empty()) << "no stage may run without its key";
}

TEST(StagePipeline, AFailedStageIsNotKept) {
  Fixture f;
  f.fail_stage_status = 3;
  auto failed = f.prepare(base_case);
  EXPECT_EQ(failed.status, 3);
  f.fail_stage_status = 0;
  f.prepare(base_case);
  ASSERT_EQ(f.runs.size(), 3u) << "the packing is reused, the failed settle stage is run again";
  EXPECT_EQ(f.runs[2].rfind("settle", 0), 0u);
}

TEST(StagePipeline, BadStageTablesNameTheKey) {
  const auto missing = casefile::CaseFile::parse("[case]\nstages = [\"packing\"]\n[stages.other]\nsolver = \"dem\"\n", "case.toml");
  try {
    read_stage_plans(missing.root());
    FAIL() << "a listed stage without its table must be an error";
  } catch (const casefile::CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("[stages.packing]"), std::string::npos) << error.what();
  }
  const auto bad_solver =
      casefile::CaseFile::parse("[case]\nstages = [\"packing\"]\n[stages.packing]\nsolver = \"yade\"\n", "case.toml");
  try {
    read_stage_plans(bad_solver.root());
    FAIL() << "an unknown solver must be an error";
  } catch (const casefile::CaseError& error) {
    EXPECT_NE(std::string(error.what()).find("stages.packing.solver = \"yade\""), std::string::npos) << error.what();
  }
}

// A stage keyed on all of [dem] (the default) keys on what the DEM computes,
// not on how it is started: a packing made on 4 ranks serves a run on 2 (the
// DEM's files do not depend on the rank count).
TEST(StagePipeline, TheRankCountAndTheMpiLauncherAreNotInTheKey) {
  const std::string whole_dem = "[case]\nstages = [\"packing\"]\n[stages.packing]\nsolver = \"dem\"\n"
                                "[dem]\nthreads = 2\nranks = 4\nmpiexec = \"mpirun\"\n";
  Fixture f;
  f.prepare(whole_dem);
  f.prepare(replaced(replaced(whole_dem, "ranks = 4", "ranks = 2"), "\"mpirun\"", "\"mpiexec.openmpi\""));
  f.prepare(replaced(whole_dem, "ranks = 4\n", ""));
  EXPECT_EQ(f.runs.size(), 1u) << "the rank count and the MPI launcher must not redo the packing";
  f.prepare(replaced(whole_dem, "threads = 2", "threads = 3"));
  EXPECT_EQ(f.runs.size(), 2u) << "the key does hold the rest of [dem]";
}
