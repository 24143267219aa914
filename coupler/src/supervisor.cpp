#include "fdcosim/launcher/supervisor.hpp"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/agent_client.hpp"
#include "fdcosim/launcher/child_process.hpp"
#include "fdcosim/launcher/mpi_command.hpp"
#include "fdcosim/launcher/placement.hpp"
#include "fdcosim/launcher/programs.hpp"
#include "fdcosim/launcher/progress.hpp"
#include "fdcosim/launcher/stage_pipeline.hpp"

namespace fdcosim::launcher {
namespace {

using Clock = std::chrono::steady_clock;
using protocol::Role;

/// Seconds the others get to stop on their own after one process failed
/// (the coupler tells the solvers to stop), then SIGTERM, then SIGKILL.
constexpr double grace_after_failure = 5.0;
constexpr double grace_after_sigterm = 3.0;
/// The same for a run with the DEM under mpirun: on SIGTERM mpirun stops its
/// ranks itself (SIGTERM, then SIGKILL about 2 s later with Open MPI 4.1),
/// and each rank is the leader of its own process group, so a SIGKILL of
/// mpirun before then would leave the ranks running without it.
constexpr double grace_after_sigterm_mpi = 10.0;
/// Seconds the coupler has to print "@listening EP" before the run is given up.
constexpr double endpoint_wait = 20.0;

/// A solver started by hand on its host ([placement] "manual"): the
/// launcher learns of it through the coupler only, so it counts as ended
/// when the coupler has.
class ManualProcess final : public LaunchedProcess {
 public:
  ManualProcess(std::string name, LaunchedProcess& coupler) : name_(std::move(name)), coupler_(coupler) {}
  const std::string& name() const override { return name_; }
  std::optional<int> poll_exit() override { return coupler_.running() ? std::nullopt : std::optional<int>(0); }
  void signal(int) override {}
  std::string describe_exit() const override { return "started by hand: the coupler reports how it ended"; }

 private:
  std::string name_;
  LaunchedProcess& coupler_;
};

/// A command line as one would type it (words separated by spaces).
std::string joined(const std::vector<std::string>& argv) {
  std::string command;
  for (const std::string& arg : argv) command += (command.empty() ? "" : " ") + arg;
  return command;
}

/// One child with its line buffers, its log file and its last stderr lines.
struct Watched {
  std::unique_ptr<LaunchedProcess> owned;  // a local or manual process
  LaunchedProcess* child = nullptr;        // owned, or a RemoteProcess its agent connection owns
  AgentConnection* agent = nullptr;        // the connection of a remote one
  std::string tag;
  std::string out_partial, err_partial;
  std::ofstream log;
  std::deque<std::string> last_errors;
  bool has_error_lines = false;
  std::optional<Clock::time_point> failed_at;
};

/// The processes of one RunPlan, from their start to the summary of how they
/// ended (supervise_run).
class Supervisor {
 public:
  Supervisor(const RunOptions& options, const ResolvedCase& resolved, RunPlan plan)
      : options_(options), resolved_(resolved), plan_(std::move(plan)) {
    live_ = ::isatty(STDOUT_FILENO);
  }

  int run() {
    const casefile::CaseFile file = resolved_.read();
    const casefile::Section root = file.root();
    coupler::CaseSettings settings = coupler::read_case_settings(root);
    read_stage_plans(root);  // validated (and marked read) here; run by run_case
    if (plan_.stage_solver) settings.participants = {*plan_.stage_solver};
    const bool coupled = settings.has(Role::fe) && settings.has(Role::dem);
    coupled_ = coupled;
    const coupler::CouplingSettings coupling = coupler::read_coupling_settings(root, coupled);
    placement_ = read_placement(root, coupling, coupled);
    mpi_ = read_mpi_request(root);
    security_ = protocol::read_security_settings(file);  // validated here; each process loads its own keys
    coupler::validate_top_level(root);
    if (settings.participants.empty()) throw std::runtime_error(file.file().string() + ": case.participants is empty");
    out_ = plan_.out ? *plan_.out : options_.out ? *options_.out : settings.output_dir;
    case_name_ = settings.name;
    case_arg_ = resolved_.file_for(out_).string();  // with --set: the case as run, written into out_
    if (placement_.any_remote()) {
      // Another host runs with the same paths: absolute ones.
      out_ = std::filesystem::absolute(out_);
      case_arg_ = std::filesystem::absolute(case_arg_).string();
    }
    std::filesystem::create_directories(out_ / "logs");

    std::vector<std::string> needed;
    if (coupled) needed.push_back("fdcosim-coupler");
    for (Role role : settings.participants) needed.push_back(solver_program(role));
    for (const auto& name : needed)
      if (!std::filesystem::exists(program_path(options_.bin_dir, name)))
        throw std::runtime_error(name + " is not built (looked in " + options_.bin_dir.string() + ")");

    begin_ = Clock::now();
    if (coupled) {
      std::vector<std::string> argv = {program_path(options_.bin_dir, "fdcosim-coupler").string(), "--case", case_arg_,
                                       "--out", out_.string()};
      if (plan_.resume_from) argv.insert(argv.end(), {"--resume", plan_.resume_from->string()});
      start("coupler", argv);
      solvers_pending_ = settings.participants;
    } else {
      std::vector<std::string> argv = {program_path(options_.bin_dir, solver_program(settings.participants[0])).string(),
                                       "--case", case_arg_, "--out", out_.string()};
      if (plan_.stage) argv.insert(argv.end(), {"--stage", *plan_.stage});
      argv.insert(argv.end(), plan_.solver_args.begin(), plan_.solver_args.end());
      start(protocol::to_string(settings.participants[0]), argv, settings.participants[0]);
    }
    say("fdcosim: " + std::string(plan_.stage ? "stage " + *plan_.stage : coupled ? "coupled run" : "solo run") +
        " of " + settings.name + ", output in " + out_.string());
    loop();
    return summarise_outcome();
  }

  /// Where run() wrote its results, and the case's name (valid after run()).
  const std::filesystem::path& output_dir() const { return out_; }
  const std::string& case_name() const { return case_name_; }

 private:
  /// Starts `argv` where [placement] puts `role` (the coupler: here).
  void start(const std::string& tag, std::vector<std::string> argv, std::optional<Role> role = std::nullopt) {
    auto w = std::make_unique<Watched>();
    w->tag = tag;
    // A resumed run adds to the logs of the run it continues.
    w->log.open(out_ / "logs" / (tag + ".log"), plan_.resume_from ? std::ios::app : std::ios::trunc);
    if (plan_.resume_from) w->log << "---- resumed from " << plan_.resume_from->string() << std::endl;
    const std::string name = std::filesystem::path(argv[0]).filename().string();
    Placement placement = role ? placement_.of(*role) : Placement{};
    // By hand only where a coupler waits for it: a manual solver's stages run here.
    if (placement.kind == Placement::Kind::manual && plan_.stage) placement = Placement{};
    // [dem] ranks > 1: the DEM starts under MPIEXEC, with the options of the
    // host that runs it (an agent builds its own).
    std::optional<MpiRequest> mpi = role == Role::dem ? mpi_ : std::nullopt;
    if (mpi) {
      mpi->solver_argv = argv;
      argv = placement.kind == Placement::Kind::agent ? mpi_command_for_agent(*mpi)
                                                      : mpi_command_line(*mpi, probe_mpi_host(mpi->mpiexec));
      if (placement.kind == Placement::Kind::local) {
        say("fdcosim: " + tag + " runs on " + std::to_string(mpi->ranks) + " MPI ranks: " + joined(argv));
        mpi_started_ = true;
      }
    }
    if (placement.kind == Placement::Kind::agent) {
      auto& agent = agents_[placement.agent_endpoint];
      if (!agent) agent = std::make_unique<AgentConnection>(placement.agent_endpoint, agent_keys(*role));
      // What the solver reads there: the case file and the stage folders, at the same paths.
      agent->put(std::filesystem::path(case_arg_).parent_path(), std::filesystem::path(case_arg_).parent_path(),
                 std::filesystem::path(case_arg_).filename());
      for (const std::string& arg : argv)
        if (const auto at = arg.find('='); arg.rfind("--", 0) != 0 && at != std::string::npos &&
                                           std::filesystem::is_directory(arg.substr(at + 1)))
          agent->put(arg.substr(at + 1), arg.substr(at + 1));
      if (!mpi) argv[0] = name;
      w->child = &agent->start(argv, name);
      w->agent = agent.get();
      say("fdcosim: " + tag + " runs on the host of the agent " + placement.agent_endpoint);
    } else if (placement.kind == Placement::Kind::manual) {
      say("fdcosim: [placement] " + tag + " = \"manual\": start it on its host now, with the same paths" +
          std::string(mpi ? " (the MPI options are this host's; coupler/README.md, \"The DEM on several MPI ranks\")"
                          : "") +
          ":\n  " + joined(argv));
      w->owned = std::make_unique<ManualProcess>(name, *watched_.front()->child);
      w->child = w->owned.get();
    } else {
      auto child = std::make_unique<ChildProcess>(name, argv, group_, environment_of(role));
      if (group_ == 0) group_ = child->pid();
      w->child = child.get();
      w->owned = std::move(child);
    }
    watched_.push_back(std::move(w));
  }

  std::vector<std::string> environment_of(std::optional<Role> role) const {
    return solver_environment(role, plan_.stage.has_value(), coupled_,
                              placement_.of(Role::fe).kind == Placement::Kind::local);
  }

  /// With [coupling.security] curve = true the agent link is CurveZMQ too:
  /// the launcher, beside the coupler, uses the coupler's key pair, and the
  /// agent of a solver's host the solver's (coupler/README.md, "Placement").
  std::optional<protocol::ClientKeys> agent_keys(Role role) const {
    if (!security_.curve) return std::nullopt;
    protocol::ClientKeys keys;
    const bool fe = role == Role::fe;
    keys.coupler_public_key = protocol::read_key_file(fe ? security_.fe_public_key : security_.dem_public_key,
                                                      fe ? "fe_public_key" : "dem_public_key");
    keys.public_key = protocol::read_key_file(security_.coupler_public_key, "coupler_public_key");
    keys.secret_key = protocol::read_key_file(security_.coupler_secret_key, "coupler_secret_key");
    return keys;
  }

  /// The results a remote solver wrote on its host, copied into out_ here.
  void collect_remote_results() {
    for (auto& w : watched_) {
      if (!w->agent) continue;
      if (w->agent->lost()) {
        say("fdcosim: the results of the " + w->tag + " stay on its host: its agent " + w->agent->endpoint() +
            " is lost");
        continue;
      }
      try {
        const std::size_t copied = w->agent->fetch(out_, out_);
        say("fdcosim: copied " + std::to_string(copied) + " result file(s) of the " + w->tag + " from " +
            w->agent->endpoint());
      } catch (const std::exception& error) {
        say("fdcosim: the results of the " + w->tag + " could not be copied from its host: " + error.what());
      }
    }
  }

  void say(const std::string& line) {
    if (live_ && progress_shown_) std::cout << "\r\033[K";
    std::cout << line << std::endl;  // flushed: a log file or a pipe shows a long stage as it runs
    progress_shown_ = false;
    show_progress(false);
  }

  void show_progress(bool timed) {
    if (!display_.has_progress()) return;
    if (live_) {
      std::cout << "\r\033[K" << display_.render() << std::flush;
      progress_shown_ = true;
    } else if (timed && std::chrono::duration<double>(Clock::now() - last_plain_progress_).count() > 10.0) {
      last_plain_progress_ = Clock::now();
      std::cout << display_.render() << std::endl;
    }
  }

  void on_line(Watched& w, const std::string& line, bool is_error) {
    w.log << line << std::endl;
    if (auto progress = parse_progress_line(line)) {
      display_.update(*progress);
      show_progress(true);
      return;
    }
    if (line.rfind("@listening ", 0) == 0 && w.tag == "coupler") {
      endpoint_ = coupler::connect_endpoint(line.substr(11));
      return;
    }
    // The lines that explain a failure: the process's own error lines (its
    // last 3), or, if it printed none, its last 2 lines on stderr.
    if (is_error) {
      const bool error_line = line.find("error") != std::string::npos;
      if (error_line && !w.has_error_lines) w.last_errors.clear();
      if (error_line || !w.has_error_lines) {
        w.last_errors.push_back(line);
        if (w.last_errors.size() > (error_line ? 3u : 2u)) w.last_errors.pop_front();
      }
      w.has_error_lines = w.has_error_lines || error_line;
    }
    say("[" + w.tag + "] " + line);
  }

  void read_from(Watched& w, int fd, bool is_error) {
    char buffer[65536];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    std::string& partial = is_error ? w.err_partial : w.out_partial;
    if (n <= 0) {
      if (!partial.empty()) on_line(w, partial, is_error);
      partial.clear();
      is_error ? w.child->close_stderr() : w.child->close_stdout();
      return;
    }
    partial.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t at; (at = partial.find('\n')) != std::string::npos;) {
      const std::string line = partial.substr(0, at);
      partial.erase(0, at + 1);
      on_line(w, line, is_error);
    }
  }

  void start_pending_solvers() {
    if (solvers_pending_.empty() || endpoint_.empty()) return;
    for (Role role : solvers_pending_) {
      std::vector<std::string> argv = {program_path(options_.bin_dir, solver_program(role)).string(), "--case", case_arg_,
                                       "--endpoint", endpoint_, "--out", out_.string()};
      argv.insert(argv.end(), plan_.solver_args.begin(), plan_.solver_args.end());
      start(protocol::to_string(role), argv, role);
    }
    solvers_pending_.clear();
  }

  void signal_all(int number) {
    for (auto& w : watched_) w->child->signal(number);
  }

  void loop() {
    std::optional<Clock::time_point> stopping_since;  // first failure or signal
    bool sent_term = false, sent_kill = false;
    while (true) {
      std::vector<pollfd> fds;
      std::vector<std::pair<Watched*, bool>> owners;
      for (auto& w : watched_) {
        if (w->child->stdout_fd() >= 0) {
          fds.push_back({w->child->stdout_fd(), POLLIN, 0});
          owners.emplace_back(w.get(), false);
        }
        if (w->child->stderr_fd() >= 0) {
          fds.push_back({w->child->stderr_fd(), POLLIN, 0});
          owners.emplace_back(w.get(), true);
        }
      }
      ::poll(fds.data(), fds.size(), agents_.empty() ? 100 : 20);
      for (std::size_t i = 0; i < fds.size(); ++i)
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR))
          read_from(*owners[i].first, fds[i].fd, owners[i].second);
      for (auto& [endpoint, agent] : agents_) agent->pump();
      for (auto& w : watched_)
        for (const auto& [line, is_error] : w->child->take_lines()) on_line(*w, line, is_error);
      start_pending_solvers();

      bool all_ended = true;
      for (auto& w : watched_) {
        const auto status = w->child->poll_exit();
        if (!status) {
          all_ended = false;
          continue;
        }
        if (*status != 0 && !w->failed_at) {
          w->failed_at = Clock::now();
          failure_order_.push_back(w.get());
          if (!stopping_since) stopping_since = Clock::now();
        }
      }
      if (all_ended && solvers_pending_.empty()) break;
      if (!solvers_pending_.empty() && !watched_.front()->child->running()) solvers_pending_.clear();
      if (!solvers_pending_.empty() && std::chrono::duration<double>(Clock::now() - begin_).count() > endpoint_wait) {
        say("fdcosim: the coupler did not report its endpoint within " + std::to_string(int(endpoint_wait)) + " s");
        solvers_pending_.clear();
        watched_.front()->child->signal(SIGTERM);
        stopping_since = Clock::now();
      }
      if (options_.signal_received && options_.signal_received->load() && !interrupted_) {
        interrupted_ = true;
        say("fdcosim: signal received, stopping every process");
        signal_all(SIGTERM);
        sent_term = true;
        stopping_since = Clock::now();
      }
      if (stopping_since) {
        const double waited = std::chrono::duration<double>(Clock::now() - *stopping_since).count();
        if (!sent_term && waited > grace_after_failure) {
          signal_all(SIGTERM);
          sent_term = true;
          stopping_since = Clock::now();
        } else if (sent_term && !sent_kill && waited > (mpi_started_ ? grace_after_sigterm_mpi : grace_after_sigterm)) {
          signal_all(SIGKILL);
          sent_kill = true;
        }
      }
    }
    if (live_ && progress_shown_) std::cout << "\n";
    collect_remote_results();
  }

  int summarise_outcome() {
    const double seconds = std::chrono::duration<double>(Clock::now() - begin_).count();
    if (failure_order_.empty() && !interrupted_) {
      std::cout << "fdcosim: run complete in " << seconds << " s; results in " << out_.string() << std::endl;
      return 0;
    }
    std::cerr << "fdcosim: run " << (interrupted_ ? "interrupted" : "failed") << " after " << seconds << " s" << std::endl;
    for (Watched* w : failure_order_) {
      std::cerr << "  " << w->child->name() << ": " << w->child->describe_exit() << std::endl;
      for (const auto& line : w->last_errors) std::cerr << "    " << line << std::endl;
    }
    std::cerr << "  logs: " << (out_ / "logs").string() << std::endl;
    return interrupted_ ? 130 : 1;
  }

  const RunOptions& options_;
  const ResolvedCase& resolved_;
  RunPlan plan_;
  std::filesystem::path out_;
  std::string case_name_;
  std::string case_arg_;
  std::vector<std::unique_ptr<Watched>> watched_;
  std::vector<Watched*> failure_order_;
  std::vector<Role> solvers_pending_;
  std::string endpoint_;
  pid_t group_ = 0;
  PlacementSettings placement_;
  bool coupled_ = false;  ///< the case couples the FE and the DEM
  std::optional<MpiRequest> mpi_;  ///< [dem] ranks > 1
  bool mpi_started_ = false;       ///< a local mpirun runs the DEM
  protocol::SecuritySettings security_;
  std::map<std::string, std::unique_ptr<AgentConnection>> agents_;
  bool live_ = false;
  bool progress_shown_ = false;
  bool interrupted_ = false;
  ProgressDisplay display_;
  Clock::time_point begin_, last_plain_progress_;
};

}  // namespace

RunOutcome supervise_run(const RunOptions& options, const ResolvedCase& resolved, const RunPlan& plan) {
  Supervisor supervisor(options, resolved, plan);
  RunOutcome outcome;
  outcome.status = supervisor.run();
  outcome.output_dir = supervisor.output_dir();
  outcome.case_name = supervisor.case_name();
  return outcome;
}

std::vector<std::string> solver_environment(std::optional<protocol::Role> role, bool stage, bool coupled,
                                            bool fe_here) {
  if (role != Role::dem || stage || !coupled || !fe_here) return {};
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return {};
  return {"OMP_WAIT_POLICY=passive"};
}

}  // namespace fdcosim::launcher
