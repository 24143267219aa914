// The DEM on several MPI ranks ([dem] ranks > 1): the command line the
// launcher builds (unchanged at one rank; Open MPI's options only where
// Open MPI would otherwise refuse or misplace the ranks), the agent's
// reading of that command (exactly MPIEXEC -np N [those options]
// fdcosim-dem ..., nothing else), the check's errors, and, with a real
// mpirun, that a stop reaches every rank and leaves no process behind.
#include "fdcosim/launcher/mpi_command.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "fdcosim/launcher/case_check.hpp"
#include "fdcosim/launcher/child_process.hpp"

using namespace fdcosim;
using namespace fdcosim::launcher;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string joined(const std::vector<std::string>& words) {
  std::string text;
  for (const auto& word : words) text += (text.empty() ? "" : " ") + word;
  return text;
}

/// The CaseError `read` throws, or "" when it throws none.
template <class Read>
std::string case_error_of(Read&& read) {
  try {
    read();
  } catch (const casefile::CaseError& error) {
    return error.what();
  }
  return "";
}

MpiRequest request_of(int ranks, bool unbind = false) {
  MpiRequest request;
  request.mpiexec = "mpirun";
  request.ranks = ranks;
  request.unbind = unbind;
  request.solver_argv = {"/opt/fdcosim/bin/fdcosim-dem", "--case", "case.toml", "--out", "out"};
  return request;
}

MpiHost open_mpi_host(int cores, bool root) {
  MpiHost host;
  host.mpiexec_path = "/usr/bin/mpirun";
  host.open_mpi = true;
  host.cores = cores;
  host.root = root;
  return host;
}

std::string case_text(const std::string& dem_keys, const std::string& placement = "") {
  return "[case]\nname = \"ranks\"\nparticipants = [\"dem\"]\n" + placement + "[dem]\nscene = \"deposition\"\n" +
         dem_keys;
}

}  // namespace

TEST(MpiCommand, OneRankStartsTheDemOnItsOwn) {
  const auto file = casefile::CaseFile::parse(case_text("threads = 2\n"), "case.toml");
  EXPECT_FALSE(read_mpi_request(file.root())) << "ranks = 1 (the default): no MPI launcher, the command as before";
  const auto one = casefile::CaseFile::parse(case_text("ranks = 1\nmpiexec = \"no-such-mpiexec\"\n"), "case.toml");
  EXPECT_FALSE(read_mpi_request(one.root()));
  EXPECT_NO_THROW(check_dem_launch(one.root(), coupler::read_case_settings(one.root()), {}))
      << "at one rank the MPI launcher is never started, so it need not exist";
}

TEST(MpiCommand, RanksWithinTheCoresGetNoOversubscription) {
  EXPECT_EQ(joined(mpi_command_line(request_of(2), open_mpi_host(2, false))),
            "/usr/bin/mpirun -np 2 /opt/fdcosim/bin/fdcosim-dem --case case.toml --out out");
}

TEST(MpiCommand, MoreRanksThanCoresAreOversubscribed) {
  // Open MPI gives a 2-core host 2 slots and refuses a third rank without it.
  EXPECT_EQ(joined(mpi_command_line(request_of(3), open_mpi_host(2, false))),
            "/usr/bin/mpirun -np 3 --oversubscribe /opt/fdcosim/bin/fdcosim-dem --case case.toml --out out");
}

TEST(MpiCommand, RootIsAllowedOnlyWhenRunningAsRoot) {
  EXPECT_FALSE(contains(joined(mpi_command_line(request_of(2), open_mpi_host(4, false))), "--allow-run-as-root"));
  EXPECT_EQ(joined(mpi_command_line(request_of(2), open_mpi_host(4, true))),
            "/usr/bin/mpirun -np 2 --allow-run-as-root /opt/fdcosim/bin/fdcosim-dem --case case.toml --out out");
}

TEST(MpiCommand, ThreadsPerRankAreNotBoundToOneCoreAndTheirCountTravels) {
  MpiHost host = open_mpi_host(8, false);
  host.omp_num_threads_set = true;
  EXPECT_EQ(joined(mpi_command_line(request_of(2, true), host)),
            "/usr/bin/mpirun -np 2 --bind-to none -x OMP_NUM_THREADS /opt/fdcosim/bin/fdcosim-dem --case case.toml "
            "--out out");
  const auto file = casefile::CaseFile::parse(case_text("ranks = 2\nthreads = 1\n"), "case.toml");
  EXPECT_FALSE(read_mpi_request(file.root())->unbind) << "one thread a rank: Open MPI's own binding is right";
  const auto threads = casefile::CaseFile::parse(case_text("ranks = 2\nthreads = 4\n"), "case.toml");
  EXPECT_TRUE(read_mpi_request(threads.root())->unbind);
}

TEST(MpiCommand, AnotherMpiGetsTheRankCountAlone) {
  MpiHost host = open_mpi_host(1, true);
  host.open_mpi = false;  // MPICH's mpiexec knows none of Open MPI's options
  EXPECT_EQ(joined(mpi_command_line(request_of(4, true), host)),
            "/usr/bin/mpirun -np 4 /opt/fdcosim/bin/fdcosim-dem --case case.toml --out out");
}

TEST(MpiCommand, TheAgentRebuildsTheCommandWithItsOwnHostsOptions) {
  const std::vector<std::string> sent = mpi_command_for_agent(request_of(3, true));
  EXPECT_EQ(joined(sent), "mpirun -np 3 --bind-to none fdcosim-dem --case case.toml --out out")
      << "the launcher cannot know the agent's cores or user: it sends the bare request";
  std::string why;
  const auto parsed = parse_mpi_command_line(sent, {"fdcosim-dem"}, why);
  ASSERT_TRUE(parsed) << why;
  EXPECT_EQ(parsed->ranks, 3);
  EXPECT_TRUE(parsed->unbind);
  EXPECT_EQ(joined(parsed->solver_argv), "fdcosim-dem --case case.toml --out out");
  // The host options of a launcher's host are accepted and decided again there.
  const auto with_options = parse_mpi_command_line(
      {"mpiexec.openmpi", "-np", "2", "--oversubscribe", "--allow-run-as-root", "-x", "OMP_NUM_THREADS",
       "fdcosim-dem", "--check", "c.toml"},
      {"fdcosim-dem"}, why);
  ASSERT_TRUE(with_options) << why;
  EXPECT_FALSE(with_options->unbind);
}

TEST(MpiCommand, TheAgentRefusesAnythingElseUnderMpirun) {
  const std::vector<std::string> programs = {"fdcosim-dem"};
  const std::vector<std::vector<std::string>> refused = {
      {"mpirun", "-np", "2", "bash", "-c", "touch /tmp/owned"},          // another program
      {"mpirun", "-np", "2", "--host", "x", "fdcosim-dem"},              // an option it does not know
      {"mpirun", "-np", "2", "-x", "LD_PRELOAD", "fdcosim-dem"},         // another variable
      {"mpirun", "-np", "2", "../bin/fdcosim-dem"},                      // a path, not its own program
      {"mpirun", "-np", "0", "fdcosim-dem"},                             // no rank
      {"mpirun", "-np", "2x", "fdcosim-dem"},
      {"mpirun", "fdcosim-dem"},                                         // no -np
      {"/tmp/mpirun", "-np", "2", "fdcosim-dem"},                        // a launcher by path
      {"sh", "-np", "2", "fdcosim-dem"},                                 // not an MPI launcher
      {"mpirun", "-np", "2"}};
  for (const auto& argv : refused) {
    std::string why;
    EXPECT_FALSE(parse_mpi_command_line(argv, programs, why)) << joined(argv) << " was accepted";
    EXPECT_FALSE(why.empty()) << joined(argv) << ": a refusal says why";
  }
}

TEST(MpiCheck, ABadRankCountIsNamedWithWhatIsExpected) {
  const auto file = casefile::CaseFile::parse(case_text("ranks = 0\n"), "case.toml");
  const std::string zero = case_error_of([&] { read_mpi_request(file.root()); });
  EXPECT_TRUE(contains(zero, "dem.ranks = 0: expected an integer in [1,")) << "ranks = 0: " << zero;
  const auto spaced = casefile::CaseFile::parse(case_text("ranks = 2\nmpiexec = \"mpirun -np 4\"\n"), "case.toml");
  const std::string options = case_error_of([&] { read_mpi_request(spaced.root()); });
  EXPECT_TRUE(contains(options, "dem.mpiexec = \"mpirun -np 4\": expected one program name")) << options;
}

TEST(MpiCheck, AMissingMpiLauncherIsNamedBeforeAnythingRuns) {
  const auto file = casefile::CaseFile::parse(case_text("ranks = 2\nmpiexec = \"no-such-mpiexec\"\n"), "case.toml");
  const std::string missing =
      case_error_of([&] { check_dem_launch(file.root(), coupler::read_case_settings(file.root()), {}); });
  EXPECT_TRUE(contains(missing, "dem.mpiexec = \"no-such-mpiexec\": not found on PATH")) << missing;
  // The default, on a PATH without it, is named too.
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/no/such/folder", 1);
  const auto by_default = casefile::CaseFile::parse(case_text("ranks = 2\n"), "case.toml");
  const std::string default_missing =
      case_error_of([&] { check_dem_launch(by_default.root(), coupler::read_case_settings(by_default.root()), {}); });
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_TRUE(contains(default_missing, "dem.mpiexec: \"mpirun\" (the default) not found on PATH (/no/such/folder)"))
      << default_missing;
  // A DEM an agent starts looks for its MPI launcher on the agent's host.
  const std::string elsewhere = "[placement]\ndem = \"agent://node7:7100\"\n";
  const auto remote = casefile::CaseFile::parse(
      case_text("ranks = 2\nmpiexec = \"no-such-mpiexec\"\n", elsewhere), "case.toml");
  EXPECT_NO_THROW(check_dem_launch(remote.root(), coupler::read_case_settings(remote.root()), {}));
}

// ---------------------------------------------------------------- a real mpirun

namespace {

/// The processes whose command line holds `marker` (not zombies: their
/// command line is empty).
int processes_with(const std::string& marker) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline", std::ios::binary);
    std::string line((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (char& c : line)
      if (c == '\0') c = ' ';
    if (contains(line, marker) && !contains(line, "mpirun")) ++count;
  }
  return count;
}

bool wait_until(const std::function<bool()>& done, double seconds) {
  const auto begin = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() > seconds) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

/// Each rank sleeps for a time no other process on the machine sleeps for.
std::string unique_sleep(int n) { return "1000." + std::to_string(::getpid()) + std::to_string(n); }

void stop_ranks_with(int number, int n) {
  if (!find_program_on_path("mpirun")) GTEST_SKIP() << "no mpirun on PATH (tools/setup-debian.sh installs Open MPI)";
  const std::string duration = unique_sleep(n);
  MpiRequest request = request_of(3);
  request.solver_argv = {find_program_on_path("sleep")->string(), duration};
  const MpiHost host = probe_mpi_host("mpirun");
  ChildProcess mpirun("fdcosim-dem", mpi_command_line(request, host), 0);
  // 3 ranks on this machine: with fewer cores the oversubscription decides
  // whether mpirun starts them at all.
  ASSERT_TRUE(wait_until([&] { return processes_with("sleep " + duration) == 3 || !mpirun.running(); }, 30.0))
      << "mpirun did not start its 3 ranks within 30 s";
  ASSERT_TRUE(mpirun.running()) << "mpirun ended before its ranks were stopped: " << mpirun.describe_exit() << " ("
                                << joined(mpi_command_line(request, host)) << ")";
  mpirun.signal(number);
  // mpirun forwards the signal to its ranks (each the leader of its own
  // process group, which a signal to mpirun alone would not reach), and
  // kills those that ignore it about 2 s later: 20 s allows a loaded machine.
  EXPECT_TRUE(wait_until([&] { return !mpirun.running(); }, 20.0)) << "mpirun did not end";
  EXPECT_TRUE(wait_until([&] { return processes_with("sleep " + duration) == 0; }, 5.0))
      << processes_with("sleep " + duration) << " rank(s) left running after mpirun ended";
  EXPECT_NE(mpirun.poll_exit().value_or(0), 0) << "a stopped run does not end as a success";
}

}  // namespace

TEST(MpiStop, SigtermReachesEveryRankAndLeavesNoProcess) { stop_ranks_with(SIGTERM, 1); }

TEST(MpiStop, SigintReachesEveryRankAndLeavesNoProcess) { stop_ranks_with(SIGINT, 2); }

// The launcher itself: a solo DEM case on 2 ranks is started under mpirun
// (said in its output), and the launcher's SIGTERM (a user's Ctrl-C
// becomes one) stops both ranks, exit 130, none left.
TEST(MpiStop, TheLaunchersStopReachesEveryRankOfItsDem) {
  if (!find_program_on_path("mpirun")) GTEST_SKIP() << "no mpirun on PATH";
  const fs::path root = fs::temp_directory_path() / ("fdcosim-mpi-stop-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "bin");
  fs::create_symlink(FDCOSIM_LAUNCHER, root / "bin" / "fdcosim");
  const std::string duration = unique_sleep(3);
  // A stand-in DEM: each rank sleeps until stopped.
  std::ofstream(root / "bin" / "fdcosim-dem") << "#!/bin/sh\nexec sleep " << duration << "\n";
  fs::permissions(root / "bin" / "fdcosim-dem", fs::perms::owner_all);
  std::ofstream(root / "case.toml") << case_text("ranks = 2\n");
  const std::string command = "cd " + root.string() + " && exec ./bin/fdcosim run case.toml --out out > out.txt 2>&1";
  ChildProcess launcher("fdcosim", {"/bin/sh", "-c", command}, 0);
  const bool started = wait_until([&] { return processes_with("sleep " + duration) == 2 || !launcher.running(); }, 30.0);
  std::ifstream log_in(root / "out.txt");
  std::stringstream log;
  if (started && launcher.running()) {
    launcher.signal(SIGTERM);
    EXPECT_TRUE(wait_until([&] { return !launcher.running(); }, 30.0)) << "the launcher did not end";
  }
  log << log_in.rdbuf();
  EXPECT_TRUE(started) << log.str();
  EXPECT_EQ(launcher.poll_exit().value_or(-1), 130) << log.str();
  EXPECT_TRUE(contains(log.str(), "dem runs on 2 MPI ranks: ")) << log.str();
  EXPECT_TRUE(contains(log.str(), " -np 2 ")) << log.str();
  EXPECT_TRUE(wait_until([&] { return processes_with("sleep " + duration) == 0; }, 5.0))
      << processes_with("sleep " + duration) << " rank(s) left running";
  fs::remove_all(root);
}
