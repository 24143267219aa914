// fdcosim-agent and the launcher's connection to it, over tcp loopback:
// it runs only the fdcosim programs of its bin folder (its DEM also under
// mpirun -np N), streams their output
// line by line with their exit status, creates missing files only, sends
// back only the output folder of a process it ran, never rewrites a file a
// host has already, and a silent agent's processes count as lost within
// agent_silence_limit.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include "fdcosim/launcher/agent.hpp"
#include "fdcosim/launcher/agent_client.hpp"
#include "fdcosim/launcher/agent_wire.hpp"
#include "fdcosim/launcher/mpi_command.hpp"

namespace fdcosim::launcher {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// An agent serving in a thread of the test on 127.0.0.1:port.
class LiveAgent {
 public:
  explicit LiveAgent(int port, std::optional<protocol::ServerKeys> curve = std::nullopt)
      : endpoint_("tcp://127.0.0.1:" + std::to_string(port)) {
    options_.listen = endpoint_;
    options_.curve = std::move(curve);
    options_.bin_dir = fs::path(FDCOSIM_LAUNCHER).parent_path();
    options_.stop = &stop_;
    options_.log = &log_;
    thread_ = std::thread([this] { run_agent(options_); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ~LiveAgent() {
    stop_ = 1;
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  std::string endpoint_;
  std::atomic<int> stop_{0};
  std::ostringstream log_;
  AgentOptions options_;
  std::thread thread_;
};

int free_port() { return 20000 + (::getpid() % 20000); }

int wait_for_exit(AgentConnection& agent, RemoteProcess& process, std::vector<std::string>& lines, double seconds) {
  const auto begin = Clock::now();
  while (process.running() && std::chrono::duration<double>(Clock::now() - begin).count() < seconds) {
    agent.pump();
    for (const auto& [line, is_error] : process.take_lines()) lines.push_back(line);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const auto& [line, is_error] : process.take_lines()) lines.push_back(line);
  return process.poll_exit().value_or(-1);
}

TEST(Agent, RunsAnFdcosimProgramAndStreamsItsOutputAndStatus) {
  LiveAgent live(free_port());
  AgentConnection agent(live.endpoint());
  RemoteProcess& process = agent.start({"fdcosim-dem", "--help"}, "fdcosim-dem");
  std::vector<std::string> lines;
  EXPECT_EQ(wait_for_exit(agent, process, lines, 20.0), 0);
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("usage:", 0) == 0; }))
      << lines.size() << " lines, none the usage";
}

TEST(Agent, RefusesAnythingButTheFdcosimPrograms) {
  LiveAgent live(free_port() + 1);
  AgentConnection agent(live.endpoint());
  try {
    agent.start({"bash", "-c", "touch /tmp/owned"}, "bash");
    FAIL() << "the agent ran bash";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("runs only fdcosim"), std::string::npos) << error.what();
  }
  try {
    agent.start({"fdcosim", "run", "case-with-a-report-command"}, "fdcosim");
    FAIL() << "the agent ran the launcher";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("runs only fdcosim"), std::string::npos) << error.what();
  }
  try {
    agent.start({"../../bin/sh"}, "sh");
    FAIL() << "the agent ran a path";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("runs only fdcosim"), std::string::npos) << error.what();
  }
}

TEST(Agent, RunsItsDemUnderMpirunAndNothingElse) {
  if (!find_program_on_path("mpirun")) GTEST_SKIP() << "no mpirun on PATH (tools/setup-debian.sh installs Open MPI)";
  LiveAgent live(free_port() + 5);
  AgentConnection agent(live.endpoint());
  // What a launcher sends for [dem] ranks = 2: the agent adds its host's
  // options (as root here: --allow-run-as-root) and its own fdcosim-dem.
  RemoteProcess& process = agent.start(mpi_command_for_agent([] {
                                         MpiRequest request;
                                         request.mpiexec = "mpirun";
                                         request.ranks = 2;
                                         request.solver_argv = {"fdcosim-dem", "--help"};
                                         return request;
                                       }()),
                                       "fdcosim-dem");
  std::vector<std::string> lines;
  EXPECT_EQ(wait_for_exit(agent, process, lines, 60.0), 0);
  // both ranks ran; rank 0 alone prints (dem_solver/README.md, "Several MPI ranks")
  EXPECT_EQ(std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("usage:", 0) == 0; }),
            1)
      << "rank 0 prints the usage, once";
  try {
    agent.start({"mpirun", "-np", "2", "bash", "-c", "touch /tmp/owned"}, "mpirun");
    FAIL() << "the agent ran bash under mpirun";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("fdcosim-dem, not \"bash\""), std::string::npos) << error.what();
  }
}

TEST(Agent, CopiesFoldersBothWaysWithinWhatItMay) {
  LiveAgent live(free_port() + 2);
  AgentConnection agent(live.endpoint());
  const fs::path root = fs::temp_directory_path() / ("fdcosim-agent-test-" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "here" / "sub");
  std::ofstream(root / "here" / "a.txt") << "alpha";
  std::ofstream(root / "here" / "sub" / "b.bin") << std::string(100000, '\x7f');
  EXPECT_EQ(agent.put(root / "here", root / "there"), 2u);
  std::ifstream b(root / "there" / "sub" / "b.bin", std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>()),
            std::string(100000, '\x7f'));
  // It never overwrites: a changed file sent again leaves its copy as it was.
  std::ofstream(root / "here" / "a.txt") << "alphabet";
  agent.put(root / "here", root / "there");
  std::ifstream kept(root / "there" / "a.txt");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), std::istreambuf_iterator<char>()), "alpha");
  // It sends back only the output folder of a process it ran for this launcher.
  EXPECT_EQ(agent.fetch(root / "there", root / "back"), 0u);
  EXPECT_FALSE(fs::exists(root / "back"));
  RemoteProcess& process = agent.start({"fdcosim-dem", "--help", "--out", (root / "there").string()}, "fdcosim-dem");
  std::vector<std::string> lines;
  wait_for_exit(agent, process, lines, 20.0);
  EXPECT_EQ(agent.fetch(root / "there", root / "back"), 2u);
  // A file this host has already with the same bytes (a shared file system) is not rewritten.
  const auto written = fs::last_write_time(root / "back" / "a.txt");
  EXPECT_EQ(agent.fetch(root / "there", root / "back"), 0u);
  EXPECT_EQ(fs::last_write_time(root / "back" / "a.txt"), written);
  fs::remove_all(root);
}

TEST(Agent, ASilentAgentsProcessesAreLostWithinTheSilenceLimit) {
  auto live = std::make_unique<LiveAgent>(free_port() + 3);
  AgentConnection agent(live->endpoint());
  // A process that outlasts the test: a coupler waiting for solvers that never come.
  const fs::path folder = fs::temp_directory_path() / ("fdcosim-agent-silent-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  std::ofstream(folder / "case.toml") << "[case]\nname = \"waiting\"\n[coupling]\nn_steps = 10\n"
                                         "endpoint = \"tcp://127.0.0.1:*\"\n";
  RemoteProcess& last = agent.start({"fdcosim-coupler", "--case", (folder / "case.toml").string(), "--out",
                                     (folder / "out").string()}, "fdcosim-coupler");
  live.reset();  // the agent is gone (as its host would be)
  const auto begin = Clock::now();
  while (!agent.lost() && std::chrono::duration<double>(Clock::now() - begin).count() < 2 * agent_silence_limit) {
    agent.pump();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - begin).count();
  EXPECT_TRUE(agent.lost());
  EXPECT_LT(seconds, agent_silence_limit + 1.0);
  EXPECT_NE(last.describe_exit().find("its host was lost"), std::string::npos) << last.describe_exit();
  fs::remove_all(folder);
}

// With CurveZMQ the agent talks only to a launcher holding an authorized
// key (the case's coupler key pair) that knows the agent's public key (the
// key of the solver it runs): a plain launcher or one with another key gets
// no answer at all, the handshake never completing.
TEST(Agent, WithCurveOnlyAnAuthorizedLauncherIsAnswered) {
  const fs::path keys = fs::temp_directory_path() / ("fdcosim-agent-keys-" + std::to_string(::getpid()));
  fs::remove_all(keys);
  protocol::make_key_set(keys);
  protocol::ServerKeys server;
  server.secret_key = protocol::read_key_file(keys / "dem.secret", "dem secret");
  server.authorized.push_back(protocol::read_key_file(keys / "coupler.public", "coupler public"));
  LiveAgent live(free_port() + 4, server);
  const auto key = [&](const char* name) { return protocol::read_key_file(keys / name, name); };
  AgentConnection authorized(live.endpoint(),
                             protocol::ClientKeys{key("dem.public"), key("coupler.public"), key("coupler.secret")});
  EXPECT_TRUE(authorized.answers(5.0));
  RemoteProcess& process = authorized.start({"fdcosim-dem", "--help"}, "fdcosim-dem");
  std::vector<std::string> lines;
  EXPECT_EQ(wait_for_exit(authorized, process, lines, 20.0), 0);
  AgentConnection plain(live.endpoint());
  EXPECT_FALSE(plain.answers(1.0)) << "a launcher without CurveZMQ was answered";
  AgentConnection stranger(live.endpoint(),
                           protocol::ClientKeys{key("dem.public"), key("fe.public"), key("fe.secret")});
  EXPECT_FALSE(stranger.answers(1.0)) << "a launcher with a key not authorized was answered";
  fs::remove_all(keys);
}

}  // namespace
}  // namespace fdcosim::launcher
