// The launcher end to end, with fdcosim-test-peer standing in for
// fdcosim-fe and fdcosim-dem (symlinked into a temporary bin folder beside
// the real fdcosim and fdcosim-coupler): a coupled run completes over ipc
// and tcp, a killed solver ends the run with its own message, a broken case
// is named by `fdcosim check`, the case's [report] command runs after the
// run (and a bad one is refused first), and SIGTERM leaves no process behind.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "peer_process.hpp"

namespace fdcosim::testing {
namespace {

namespace fs = std::filesystem;

class Launcher : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("fdcosim-launcher-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "bin");
    fs::create_symlink(FDCOSIM_LAUNCHER, root_ / "bin" / "fdcosim");
    fs::create_symlink(FDCOSIM_COUPLER, root_ / "bin" / "fdcosim-coupler");
    fs::create_symlink(FDCOSIM_TEST_PEER, root_ / "bin" / "fdcosim-fe");
    fs::create_symlink(FDCOSIM_TEST_PEER, root_ / "bin" / "fdcosim-dem");
  }
  void TearDown() override { fs::remove_all(root_); }

  void write_case(const std::string& name, const std::string& text) { std::ofstream(root_ / name) << text; }

  /// A tool of the project as the launcher finds it: share/fdcosim/ beside the bin folder.
  void write_tool(const std::string& name, const std::string& text) {
    fs::create_directories(root_ / "share" / "fdcosim");
    std::ofstream(root_ / "share" / "fdcosim" / name) << text;
  }

  /// Runs `fdcosim ARGS` in the temp folder; returns the exit status, output in `output`.
  int fdcosim(const std::string& args, std::string& output, const std::string& env = "") {
    const fs::path log = root_ / "launcher-output.txt";
    const std::string command = "cd " + root_.string() + " && " + env + " ./bin/fdcosim " + args + " > " +
                                log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    output = text.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  /// Processes whose command line mentions the temp folder (ours, still alive).
  int processes_left() const {
    int n = 0;
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string pid = entry.path().filename().string();
      if (pid.find_first_not_of("0123456789") != std::string::npos || pid == std::to_string(::getpid())) continue;
      std::ifstream cmdline(entry.path() / "cmdline");
      std::string text((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
      std::ifstream stat(entry.path() / "stat");
      std::string stat_text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
      const bool zombie = stat_text.find(") Z ") != std::string::npos;
      if (!zombie && text.find(root_.string()) != std::string::npos) ++n;
    }
    return n;
  }

  fs::path root_;
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const char* coupled_case = "[case]\nname = \"scripted\"\n[coupling]\nn_steps = 200\nscheme = \"parallel\"\naccept_lag_error = true\n";

TEST_F(Launcher, CoupledRunCompletesAndKeepsTheLogs) {
  write_case("case.toml", coupled_case);
  std::string output;
  ASSERT_EQ(fdcosim("run case.toml --out out", output), 0) << output;
  EXPECT_TRUE(contains(output, "[coupler] fdcosim-coupler: run complete: 200 steps")) << output;
  EXPECT_TRUE(contains(output, "[fe] fdcosim-fe: done, 200 steps")) << output;
  EXPECT_TRUE(contains(output, "fdcosim: run complete")) << output;
  EXPECT_TRUE(contains(output, "fdcosim: the case has no [report] command: no report written")) << output;
  for (const char* log : {"coupler.log", "fe.log", "dem.log"}) EXPECT_TRUE(fs::exists(root_ / "out" / "logs" / log)) << log;
  // The default endpoint is an ipc socket in the output folder; the coupler
  // removes it when it is done, so the folder holds results only.
  EXPECT_FALSE(fs::exists(root_ / "out" / "coupler.ipc"));
}

TEST_F(Launcher, CoupledRunOverTcpCompletes) {
  write_case("case.toml", "[case]\nname = \"tcp\"\n[coupling]\nn_steps = 100\nendpoint = \"tcp://127.0.0.1:*\"\n");
  std::string output;
  ASSERT_EQ(fdcosim("run case.toml --out out", output), 0) << output;
  EXPECT_TRUE(contains(output, "run complete: 100 steps")) << output;
}

// The failing process is named with its own exit, and the coupler's message
// names the participant and the step where it was lost.
TEST_F(Launcher, DyingSolverFailsTheRunWithItsMessage) {
  write_case("case.toml", "[case]\nname = \"dies\"\n[coupling]\nn_steps = 200\nscheme = \"serial\"\n");
  std::string output;
  EXPECT_EQ(fdcosim("run case.toml --out out", output, "FDCOSIM_TEST_FAULT=dem:die:50"), 1) << output;
  EXPECT_TRUE(contains(output, "fdcosim: run failed")) << output;
  EXPECT_TRUE(contains(output, "fdcosim-dem: exit status 3")) << output;
  EXPECT_TRUE(contains(output, "participant dem lost its connection")) << output;
  // The DEM dies as it begins step 50; its forces of step 49 may die with
  // it (_Exit does not flush), so the serial coupler is waiting for the
  // DEM's step 49 or 50.
  EXPECT_TRUE(contains(output, "at step 49 (t = ") || contains(output, "at step 50 (t = ")) << output;
}

// The trace a launcher run records replays to one live solver process
// through fdcosim-coupler --replay, with no difference (deterministic peer).
TEST_F(Launcher, RecordedTraceReplaysToOneSolver) {
  write_case("case.toml", "[case]\nname = \"traced\"\n[coupling]\nn_steps = 50\ntrace = true\n");
  std::string output;
  ASSERT_EQ(fdcosim("run case.toml --out out", output), 0) << output;
  ASSERT_TRUE(fs::exists(root_ / "out" / "trace.h5"));
  const std::string endpoint = "ipc://" + (root_ / "replay.ipc").string();
  PeerProcess dem({FDCOSIM_TEST_PEER, "--role", "dem", "--endpoint", endpoint});
  const std::string command = "cd " + root_.string() + " && ./bin/fdcosim-coupler --replay out/trace.h5 --role dem " +
                              "--endpoint " + endpoint + " --tolerance 0 > replay.txt 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(root_ / "replay.txt");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_TRUE(contains(text, "replay: 50 steps, max |difference| = 0")) << text;
  EXPECT_EQ(dem.wait_for(5.0), std::optional<int>(0));
}

TEST_F(Launcher, CheckNamesTheBrokenKey) {
  write_case("good.toml", coupled_case);
  std::string output;
  EXPECT_EQ(fdcosim("check good.toml", output), 0) << output;
  EXPECT_TRUE(contains(output, "fdcosim-fe: case is valid")) << output;
  write_case("bad.toml", "[case]\nname = \"x\"\n[coupling]\nn_steps = 10\nschme = \"serial\"\n");
  EXPECT_EQ(fdcosim("check bad.toml", output), 1) << output;
  EXPECT_TRUE(contains(output, "bad.toml: unknown key coupling.schme")) << output;
  write_case("range.toml", "[case]\nname = \"x\"\n[coupling]\nn_steps = 10\ntimeout = -1\n");
  EXPECT_EQ(fdcosim("check range.toml", output), 1) << output;
  EXPECT_TRUE(contains(output, "coupling.timeout = -1")) << output;
}

// The report a case names in [report] command runs after a successful run,
// found among the project's tools (share/fdcosim/ beside the bin folder),
// under python3 for a .py, with the placeholders replaced: the marker it
// writes holds the case's name and a wall time that covers the run.
TEST_F(Launcher, ReportCommandRunsAfterASuccessfulRun) {
  write_tool("marker_report.py",
             "import sys\nopen(sys.argv[1] + '/report-marker', 'w').write(sys.argv[2] + ' ' + sys.argv[3])\n");
  write_case("case.toml", std::string(coupled_case) + "[report]\ncommand = \"marker_report.py {results} {case} {wall_time}\"\n");
  std::string output;
  ASSERT_EQ(fdcosim("run case.toml --out out", output), 0) << output;
  EXPECT_TRUE(contains(output, "fdcosim: report: ")) << output;
  std::ifstream marker(root_ / "out" / "report-marker");
  ASSERT_TRUE(marker) << output;
  std::string case_name;
  double wall_time = 0.0;
  marker >> case_name >> wall_time;
  EXPECT_EQ(case_name, "scripted");
  EXPECT_GT(wall_time, 0.0);
  EXPECT_LT(wall_time, 120.0);  // the test's own time limit
}

// A report that fails fails the run, with its exit status and its output.
TEST_F(Launcher, FailingReportFailsTheRun) {
  write_tool("failing_report.py", "import sys\nprint('failing_report: no results')\nsys.exit(4)\n");
  write_case("case.toml", std::string(coupled_case) + "[report]\ncommand = \"failing_report.py {results}\"\n");
  std::string output;
  EXPECT_EQ(fdcosim("run case.toml --out out", output), 4) << output;
  EXPECT_TRUE(contains(output, "fdcosim: run complete")) << output;
  EXPECT_TRUE(contains(output, "failing_report: no results")) << output;
  EXPECT_TRUE(contains(output, "fdcosim: error: the report failed (exit 4)")) << output;
}

// A bad [report] is refused before anything starts (no output folder is
// made), by `fdcosim run` as by `fdcosim check`, naming the key, the value
// and what was expected; a good one passes the check.
TEST_F(Launcher, BadReportIsRefusedBeforeAnythingRuns) {
  write_tool("marker_report.py", "print('a report')\n");
  const std::string missing = (root_ / "share" / "fdcosim" / "no_such_report.py").string();
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"command = \"marker_report.py {result}\"",
       "report.command = \"marker_report.py {result}\": unknown placeholder {result}: expected {results}, {case} "
       "or {wall_time}"},
      {"command = \"marker_report.py {results\"", "\"{\" without its \"}\" in \"{results\""},
      {"command = \"marker_report.py results}\"", "\"}\" without its \"{\" in \"results}\""},
      {"command = \"{results}/report.py\"", "expected a program first, not a placeholder"},
      {"command = \"no_such_report.py {results}\"", "no program " + missing},
      {"command = \" \"", "report.command = \" \": expected a program and its arguments"},
      {"command = \"marker_report.py\"\ncomand = \"marker_report.py\"", "unknown key report.comand"},
      {"script = \"pullout\"", "report.script = \"pullout\": replaced by [report] command"},
  };
  std::string output;
  for (const auto& [lines, message] : bad) {
    write_case("case.toml", std::string(coupled_case) + "[report]\n" + lines + "\n");
    EXPECT_EQ(fdcosim("run case.toml --out out", output), 1) << output;
    EXPECT_TRUE(contains(output, message)) << output;
    EXPECT_FALSE(fs::exists(root_ / "out")) << output;
    EXPECT_EQ(fdcosim("check case.toml", output), 1) << output;
    EXPECT_TRUE(contains(output, message)) << output;
  }
  write_case("case.toml", std::string(coupled_case) +
                              "[report]\ncommand = \"marker_report.py {results} --case-name {case}\"\n");
  EXPECT_EQ(fdcosim("check case.toml", output), 0) << output;
  EXPECT_TRUE(contains(output, "[report] are valid")) << output;
}

// SIGTERM to the launcher reaches every process; nothing is left running.
TEST_F(Launcher, SigtermStopsEverythingAndLeavesNoOrphans) {
  write_case("case.toml", "[case]\nname = \"long\"\n[coupling]\nn_steps = 1000000\n");
  ::setenv("FDCOSIM_TEST_STEP_SECONDS", "0.001", 1);
  PeerProcess launcher({(root_ / "bin" / "fdcosim").string(), "run", (root_ / "case.toml").string(), "--out",
                        (root_ / "out").string()});
  ::unsetenv("FDCOSIM_TEST_STEP_SECONDS");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_EQ(processes_left(), 4) << "launcher, coupler and two solvers should be running";
  ::kill(launcher.pid(), SIGTERM);
  const auto status = launcher.wait_for(8.0);
  ASSERT_TRUE(status) << "launcher still running after SIGTERM";
  EXPECT_EQ(*status, 130);
  EXPECT_EQ(processes_left(), 0);
}

}  // namespace
}  // namespace fdcosim::testing
