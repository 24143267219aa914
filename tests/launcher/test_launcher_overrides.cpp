// `fdcosim run|check CASE --set KEY=VALUE` end to end: the real fdcosim,
// fdcosim-coupler and fdcosim-dem, with fdcosim-test-peer standing in for the
// solvers of a coupled run (symlinked into a temporary bin folder, as in
// tests/coupler/test_launcher.cpp). An override reaches the process that reads
// the key, the case as run is written into the output folder, and a bad key
// is named by its --set argument with nothing started.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class LauncherOverrides : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("fdcosim-overrides-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "bin");
    fs::create_symlink(FDCOSIM_LAUNCHER, root_ / "bin" / "fdcosim");
    fs::create_symlink(FDCOSIM_COUPLER, root_ / "bin" / "fdcosim-coupler");
  }
  void TearDown() override { fs::remove_all(root_); }

  /// The coupled run's solvers are scripted peers.
  void with_scripted_solvers() {
    fs::create_symlink(FDCOSIM_TEST_PEER, root_ / "bin" / "fdcosim-fe");
    fs::create_symlink(FDCOSIM_TEST_PEER, root_ / "bin" / "fdcosim-dem");
  }
  /// A DEM-only case is checked by the real DEM solver.
  void with_real_dem() { fs::create_symlink(FDCOSIM_DEM, root_ / "bin" / "fdcosim-dem"); }

  void write_case(const fs::path& name, const std::string& text) {
    fs::create_directories((root_ / name).parent_path());
    std::ofstream(root_ / name) << text;
  }

  /// Runs `fdcosim ARGS` in the temp folder; returns the exit status, output in `output`.
  int fdcosim(const std::string& args, std::string& output) {
    const fs::path log = root_ / "launcher-output.txt";
    const std::string command = "cd " + root_.string() + " && ./bin/fdcosim " + args + " > " + log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    output = read_text(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path root_;
};

const char* const coupled_case = "[case]\nname = \"scripted\"\n[coupling]\nn_steps = 200\nscheme = \"parallel\"\naccept_lag_error = true\n";

// A solo DEM case the real fdcosim-dem --check validates ([dem.pull] is read
// by every scene).
const char* const dem_case = R"(
[case]
name = "dem_only"
participants = ["dem"]

[dem]
scene = "deposition"

[dem.pull]
speed = 0.02
)";

// (1) + (2): the override reaches the coupler, which runs 50 steps instead of
// the case's 200, and the scripted solvers follow it; the case as run is the
// output folder's case.toml (with the override, the original's folder as
// base_dir), and that file is what the processes were given.
TEST_F(LauncherOverrides, RunUsesTheOverriddenValueAndRecordsTheCaseAsRun) {
  with_scripted_solvers();
  write_case("cases/scripted/case.toml", coupled_case);
  std::string output;
  ASSERT_EQ(fdcosim("run cases/scripted --set coupling.n_steps=50 --set coupling.scheme=serial --out out", output), 0)
      << output;
  EXPECT_TRUE(contains(output, "fdcosim: overrides applied: coupling.n_steps = 50, coupling.scheme = \"serial\""))
      << output;
  EXPECT_TRUE(contains(output, "[coupler] fdcosim-coupler: run complete: 50 steps")) << output;
  EXPECT_TRUE(contains(output, "[fe] fdcosim-fe: done, 50 steps")) << output;

  const std::string as_run = read_text(root_ / "out" / "case.toml");
  EXPECT_TRUE(contains(as_run, "--set coupling.n_steps=50 --set coupling.scheme=serial")) << as_run;
  EXPECT_TRUE(contains(as_run, "n_steps = 50")) << as_run;
  EXPECT_TRUE(contains(as_run, "scheme = \"serial\"")) << as_run;
  EXPECT_TRUE(contains(as_run, "base_dir = \"" + (root_ / "cases" / "scripted").string() + "\"")) << as_run;
  EXPECT_TRUE(contains(read_text(root_ / "cases" / "scripted" / "case.toml"), "n_steps = 200"))
      << "the original case is left as it was";
  EXPECT_TRUE(contains(read_text(root_ / "out" / "logs" / "coupler.log"), "run complete: 50 steps"));
}

// (1) with a real solver: fdcosim-dem --check reads the overridden scene (a
// bare word taken as a string), and `check` writes nothing into the case folder.
TEST_F(LauncherOverrides, CheckPassesTheOverrideToTheSolver) {
  with_real_dem();
  write_case("case.toml", dem_case);
  std::string output;
  ASSERT_EQ(fdcosim("check case.toml --set dem.scene=rigid_pipe --set dem.pull.speed=0.01", output), 0) << output;
  EXPECT_TRUE(contains(output, "(scene rigid_pipe)")) << output;
  EXPECT_FALSE(fs::exists(root_ / "results")) << "check runs nothing and writes no output folder";
}

// (3): a key the DEM does not know is named by its --set argument, by
// `check` and by `run`, and `run` starts nothing (no output folder, no log).
TEST_F(LauncherOverrides, ABadKeyIsNamedByItsOverrideAndNothingStarts) {
  with_real_dem();
  write_case("case.toml", dem_case);
  std::string output;
  EXPECT_EQ(fdcosim("check case.toml --set dem.pull.sped=0.01", output), 1) << output;
  EXPECT_TRUE(contains(output, "fdcosim: error: --set dem.pull.sped=0.01: unknown key dem.pull.sped = 0.01: not a "
                               "key of [dem.pull]"))
      << output;

  EXPECT_EQ(fdcosim("run case.toml --set dem.pull.sped=0.01 --out out", output), 1) << output;
  EXPECT_TRUE(contains(output, "--set dem.pull.sped=0.01: unknown key dem.pull.sped")) << output;
  EXPECT_TRUE(contains(output, "nothing was started")) << output;
  EXPECT_FALSE(fs::exists(root_ / "out")) << output;

  // A key of the launcher's own sections: the same, from the launcher's reader.
  EXPECT_EQ(fdcosim("run case.toml --set coupling.timeout=-1 --out out", output), 1) << output;
  EXPECT_TRUE(contains(output, "--set coupling.timeout=-1: coupling.timeout = -1: expected")) << output;
  EXPECT_FALSE(fs::exists(root_ / "out")) << output;
}

// An override of the section of a solver the case does not run would be read
// by no one: it is refused, naming the override.
TEST_F(LauncherOverrides, AnOverrideOfASolverThatDoesNotRunIsRefused) {
  with_real_dem();
  write_case("case.toml", dem_case);
  std::string output;
  EXPECT_EQ(fdcosim("check case.toml --set fe.material.law=kondner", output), 1) << output;
  EXPECT_TRUE(contains(output, "--set fe.material.law=kondner: no fdcosim-fe runs in this case")) << output;
}

// A malformed --set is refused by the launcher itself, naming the argument and the form.
TEST_F(LauncherOverrides, AMalformedSetIsRefusedBeforeTheCaseIsRead) {
  std::string output;
  EXPECT_EQ(fdcosim("run no-such-case --set fe.pull.speed", output), 2) << output;
  EXPECT_TRUE(contains(output, "--set fe.pull.speed: no '=' in it; expected --set KEY=VALUE")) << output;
  EXPECT_EQ(fdcosim("check no-such-case --set =1", output), 2) << output;
  EXPECT_TRUE(contains(output, "--set =1: the key is empty")) << output;
  EXPECT_EQ(fdcosim("check no-such-case --set", output), 2) << output;
  EXPECT_TRUE(contains(output, "--set needs KEY=VALUE")) << output;
}

}  // namespace

// A case's expected error ([report.expected_error], what the pull-out report
// tells its reader about how far to trust the case) is checked with the
// case: its errors are required and bounded, a misspelt key is named.
TEST(LauncherReport, TheExpectedErrorIsCheckedWithTheCase) {
  const fs::path root = fs::temp_directory_path() / ("fdcosim-report-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "bin");
  fs::create_symlink(FDCOSIM_LAUNCHER, root / "bin" / "fdcosim");
  fs::create_symlink(FDCOSIM_COUPLER, root / "bin" / "fdcosim-coupler");
  fs::create_symlink(FDCOSIM_DEM, root / "bin" / "fdcosim-dem");
  // The report's program must exist among the tools beside the bin folder; check does not run it.
  fs::create_directories(root / "share" / "fdcosim");
  std::ofstream(root / "share" / "fdcosim" / "pullout_report.py") << "\n";
  const std::string base = std::string(dem_case) + "[report]\ncommand = \"pullout_report.py {results}\"\n"
                           "[report.expected_error]\n"
                           "reference = \"cases/pullout_mdpe\"\nsource = \"docs/validation.md\"\n";
  auto check = [&](const std::string& extra, std::string& output) {
    std::ofstream(root / "case.toml") << base << extra;
    const std::string command = "cd " + root.string() + " && ./bin/fdcosim check case.toml > out.txt 2>&1";
    const int status = std::system(command.c_str());
    output = read_text(root / "out.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  std::string output;
  EXPECT_EQ(check("peak_pull_force = 0.021\nleading_end_strain_at_peak = -0.01\nseed_spread = 0.05\n", output), 0)
      << output;
  EXPECT_EQ(check("peak_pull_force = 0.021\n", output), 1);
  EXPECT_TRUE(contains(output, "report.expected_error.leading_end_strain_at_peak")) << output;
  EXPECT_EQ(check("peak_pull_force = 2.1\nleading_end_strain_at_peak = 0.0\n", output), 1);
  EXPECT_TRUE(contains(output, "report.expected_error.peak_pull_force = 2.1")) << output;
  EXPECT_EQ(check("peak_pull_force = 0.0\nleading_end_strain_at_peak = 0.0\npeak_force = 0.1\n", output), 1);
  EXPECT_TRUE(contains(output, "report.expected_error.peak_force")) << output;
  fs::remove_all(root);
}
