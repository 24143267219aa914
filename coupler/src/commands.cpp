#include "fdcosim/launcher/commands.hpp"

#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/coupler/settings.hpp"
#include "fdcosim/launcher/child_process.hpp"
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
constexpr double endpoint_wait = 20.0;

std::filesystem::path executable(const std::filesystem::path& bin_dir, const std::string& name) { return bin_dir / name; }

std::string solver_name(Role role) { return "fdcosim-" + protocol::to_string(role); }

/// One child with its line buffers, its log file and its last stderr lines.
struct Watched {
  std::unique_ptr<ChildProcess> child;
  std::string tag;
  std::string out_partial, err_partial;
  std::ofstream log;
  std::deque<std::string> last_errors;
  bool has_error_lines = false;
  std::optional<Clock::time_point> failed_at;
};

/// What one Runner starts: the case's own run, or one of its stages (a solo
/// run of the stage's solver with `--stage NAME`, into the stage's folder).
struct RunPlan {
  std::optional<std::string> stage;          ///< the stage's name, for a stage run
  std::optional<Role> stage_solver;          ///< its solver
  std::optional<std::filesystem::path> out;  ///< the stage's folder
  std::vector<std::string> solver_args;      ///< e.g. --stage-dir NAME=FOLDER for the earlier stages
};

class Runner {
 public:
  Runner(const RunOptions& options, const ResolvedCase& resolved, RunPlan plan = {})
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
    const coupler::CouplingSettings coupling = coupler::read_coupling_settings(root, coupled);
    coupler::validate_top_level(root);
    if (settings.participants.empty()) throw std::runtime_error(file.file().string() + ": case.participants is empty");
    out_ = plan_.out ? *plan_.out : options_.out ? *options_.out : settings.output_dir;
    case_name_ = settings.name;
    case_arg_ = resolved_.file_for(out_).string();  // with --set: the case as run, written into out_
    std::filesystem::create_directories(out_ / "logs");

    std::vector<std::string> needed;
    if (coupled) needed.push_back("fdcosim-coupler");
    for (Role role : settings.participants) needed.push_back(solver_name(role));
    for (const auto& name : needed)
      if (!std::filesystem::exists(executable(options_.bin_dir, name)))
        throw std::runtime_error(name + " is not built (looked in " + options_.bin_dir.string() + ")");

    begin_ = Clock::now();
    if (coupled) {
      start("coupler", {executable(options_.bin_dir, "fdcosim-coupler").string(), "--case", case_arg_, "--out",
                        out_.string()});
      solvers_pending_ = settings.participants;
    } else {
      std::vector<std::string> argv = {executable(options_.bin_dir, solver_name(settings.participants[0])).string(),
                                       "--case", case_arg_, "--out", out_.string()};
      if (plan_.stage) argv.insert(argv.end(), {"--stage", *plan_.stage});
      argv.insert(argv.end(), plan_.solver_args.begin(), plan_.solver_args.end());
      start(protocol::to_string(settings.participants[0]), argv);
    }
    say("fdcosim: " + std::string(plan_.stage ? "stage " + *plan_.stage : coupled ? "coupled run" : "solo run") +
        " of " + settings.name + ", output in " + out_.string());
    loop();
    return report();
  }

  /// Where run() wrote its results, and the case's name (valid after run()).
  const std::filesystem::path& output_dir() const { return out_; }
  const std::string& case_name() const { return case_name_; }

 private:
  void start(const std::string& tag, const std::vector<std::string>& argv) {
    auto w = std::make_unique<Watched>();
    w->tag = tag;
    w->log.open(out_ / "logs" / (tag + ".log"));
    w->child = std::make_unique<ChildProcess>(std::filesystem::path(argv[0]).filename().string(), argv, group_);
    if (group_ == 0) group_ = w->child->pid();
    watched_.push_back(std::move(w));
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
      std::vector<std::string> argv = {executable(options_.bin_dir, solver_name(role)).string(), "--case", case_arg_,
                                       "--endpoint", endpoint_, "--out", out_.string()};
      argv.insert(argv.end(), plan_.solver_args.begin(), plan_.solver_args.end());
      start(protocol::to_string(role), argv);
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
      ::poll(fds.data(), fds.size(), 100);
      for (std::size_t i = 0; i < fds.size(); ++i)
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR))
          read_from(*owners[i].first, fds[i].fd, owners[i].second);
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
        } else if (sent_term && !sent_kill && waited > grace_after_sigterm) {
          signal_all(SIGKILL);
          sent_kill = true;
        }
      }
    }
    if (live_ && progress_shown_) std::cout << "\n";
  }

  int report() {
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
  bool live_ = false;
  bool progress_shown_ = false;
  bool interrupted_ = false;
  ProgressDisplay display_;
  Clock::time_point begin_, last_plain_progress_;
};

/// `[report] script = "pullout"` or `"triaxial"`: after a successful run the
/// launcher writes the scene's report (the pull-out's summary.json, report.md
/// and plots/; the triaxial test's triaxial.png) with the matching
/// script of share/fdcosim/ beside the bin folder.
std::optional<std::string> read_report_script(const casefile::Section& root) {
  const auto report = root.optional_section("report");
  if (!report) return std::nullopt;
  const std::string script =
      report->required_text("script", {"pullout", "triaxial"},
                            "the report written after the run (tools/pullout_report.py, tools/plot_triaxial.py)");
  // What the report tells its reader about how far to trust the case: its
  // error against a finer reference, as the last study measured it.
  if (const auto expected = report->optional_section("expected_error")) {
    expected->required_text("reference", {}, "the case the errors are measured against");
    expected->required_text("source", {}, "where they were measured: a study file, or the section of docs/ "
                                          "with the runs and their commands");
    expected->text("measured", "", {}, "the commit and date of the runs");
    for (const char* key : {"peak_pull_force", "leading_end_strain_at_peak"}) {
      expected->required_number(key, casefile::between(-1.0, 1.0),
                                "relative error of the study's mean against the reference's (0.05: 5 % above)");
    }
    expected->number("seed_spread", 0.0, casefile::between(0.0, 1.0),
                     "this case's own relative scatter between packings: how far one run strays from its mean");
    expected->finish();
  }
  report->finish();
  return script;
}

/// A Python tool of share/fdcosim/ beside the bin folder (coupler/CMakeLists.txt copies them there).
std::filesystem::path tool_script(const std::filesystem::path& bin_dir, const std::string& name) {
  return bin_dir.parent_path() / "share" / "fdcosim" / name;
}

int write_report(const std::string& script, const std::filesystem::path& bin_dir, const std::filesystem::path& out,
                 const std::string& case_name, double wall_seconds) {
  const std::filesystem::path program = tool_script(bin_dir, script + "_report.py");
  if (!std::filesystem::exists(program)) {
    std::cerr << "fdcosim: error: the report script " << program.string() << " is missing (build the project)"
              << std::endl;
    return 1;
  }
  std::string output;
  const int status = run_to_end({FDCOSIM_PYTHON, program.string(), out.string(), "--case-name", case_name,
                                 "--wall-time", std::to_string(wall_seconds)},
                                output);
  std::cout << output << std::flush;
  if (status != 0) std::cerr << "fdcosim: error: the report failed (exit " << status << ")" << std::endl;
  return status;
}

/// A fresh folder under the system's temporary folder, removed with its content.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fdcosim-check-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The launcher's own reading of the case, which throws CaseError; with
/// overrides, an error naming a key one of them set names that override.
template <class Read>
auto read_naming_overrides(const std::vector<CaseOverride>& overrides, Read&& read) {
  try {
    return read();
  } catch (const casefile::CaseError& error) {
    if (auto blamed = blame_override(error.what(), overrides)) throw casefile::CaseError(*blamed);
    throw;
  }
}

/// check_case on a resolved case, writing what it finds to `out`.
int check_resolved(const ResolvedCase& resolved, const std::filesystem::path& bin_dir, std::ostream& out) {
  const std::vector<CaseOverride>& overrides = resolved.overrides();
  const casefile::CaseFile file = resolved.read();
  const casefile::Section root = file.root();
  const coupler::CaseSettings settings = read_naming_overrides(overrides, [&] {
    const coupler::CaseSettings case_settings = coupler::read_case_settings(root);
    const bool coupled = case_settings.has(Role::fe) && case_settings.has(Role::dem);
    coupler::read_coupling_settings(root, coupled);
    return case_settings;
  });
  const std::vector<StagePlan> stages = read_naming_overrides(overrides, [&] {
    const std::vector<StagePlan> plans = read_stage_plans(root);
    read_report_script(root);
    coupler::validate_top_level(root);
    return plans;
  });
  // [fe] and [dem] are checked by their solvers; one that does not run would
  // let an override of its section pass unread.
  for (const auto& override_ : overrides) {
    const auto role = protocol::parse_role(override_.key.substr(0, override_.key.find('.')));
    const bool stage_reads_it = std::any_of(stages.begin(), stages.end(), [&](const StagePlan& stage) {
      return role && stage.solver == protocol::to_string(*role);
    });
    if (role && !settings.has(*role) && !stage_reads_it)
      throw casefile::CaseError("--set " + override_.argument + ": no " + solver_name(*role) +
                                " runs in this case (see [case] participants), so [" + protocol::to_string(*role) +
                                "] is not read");
  }
  out << file.file().string() << (overrides.empty() ? "" : " with its --set overrides")
      << ": [case], [coupling], [output]" << (stages.empty() ? "" : ", [stages]") << " are valid" << std::endl;
  // The solvers check a file: with overrides, the resolved case written into a scratch folder.
  std::optional<ScratchFolder> scratch;
  if (!overrides.empty()) scratch.emplace();
  const std::filesystem::path case_file = resolved.file_for(scratch ? scratch->path() : std::filesystem::path());
  int status = 0;
  std::vector<std::string> blamed;
  for (Role role : settings.participants) {
    const std::string name = solver_name(role);
    const auto program = executable(bin_dir, name);
    if (!std::filesystem::exists(program)) {
      out << name << " is not built yet (looked in " << bin_dir.string() << "): [" << protocol::to_string(role)
          << "] not checked" << std::endl;
      status = 1;
      continue;
    }
    std::string output;
    const int exit_status = run_to_end({program.string(), "--check", case_file.string()}, output);
    out << output;
    if (!output.empty() && output.back() != '\n') out << "\n";
    if (exit_status != 0) {
      out << name << " --check: [" << protocol::to_string(role) << "] is not valid" << std::endl;
      status = 1;
      std::istringstream lines(output);
      for (std::string line; std::getline(lines, line);)
        if (auto named = blame_override(line, overrides)) blamed.push_back(*named);
    }
  }
  for (const auto& line : blamed) out << "fdcosim: error: " << line << std::endl;
  return status;
}

}  // namespace

int run_case(const RunOptions& options) {
  ::signal(SIGPIPE, SIG_IGN);
  const auto begin = Clock::now();
  const ResolvedCase resolved(options.case_path, options.overrides);
  if (!options.overrides.empty()) {
    std::cout << "fdcosim: overrides applied: " << describe_overrides(options.overrides) << std::endl;
    // The case file was checked by whoever wrote it; an override was not:
    // check the case with it before anything starts.
    std::ostringstream check_output;
    if (check_resolved(resolved, options.bin_dir, check_output) != 0) {
      std::cerr << check_output.str()
                << "fdcosim: error: the case with its --set overrides is not valid; nothing was started" << std::endl;
      return 1;
    }
  }
  const casefile::CaseFile file = resolved.read();
  const std::optional<std::string> report_script = read_report_script(file.root());
  const std::vector<StagePlan> stages = read_stage_plans(file.root());
  RunPlan main_run;
  if (!stages.empty()) {
    const StageCache cache(options.stage_cache ? *options.stage_cache : StageCache::default_root());
    const auto version_of = [&](const StagePlan& plan) {
      return declared_stage_version(executable(options.bin_dir, "fdcosim-" + plan.solver), plan.name);
    };
    const auto run_stage = [&](const StagePlan& plan, const std::vector<std::string>& earlier,
                               const std::filesystem::path& folder) {
      RunPlan stage_run;
      stage_run.stage = plan.name;
      stage_run.stage_solver = plan.solver == "fe" ? Role::fe : Role::dem;
      stage_run.out = folder;
      stage_run.solver_args = earlier;
      return Runner(options, resolved, stage_run).run();
    };
    const PreparedStages prepared =
        prepare_stages(file, stages, cache, version_of, run_stage, options.fresh_stages, std::cout);
    if (prepared.status != 0) return prepared.status;
    main_run.solver_args = prepared.solver_args;
    if (options.signal_received && options.signal_received->load()) return 130;
  }
  Runner runner(options, resolved, main_run);
  const int status = runner.run();
  if (status != 0 || !report_script) return status;
  return write_report(*report_script, options.bin_dir, runner.output_dir(), runner.case_name(),
                      std::chrono::duration<double>(Clock::now() - begin).count());
}

namespace {

/// Replaces this process with `argv` (argv[0] the program's path); returns 1,
/// saying why, only when it cannot start.
int exec_program(std::vector<std::string> argv) {
  std::vector<char*> pointers;
  for (auto& arg : argv) pointers.push_back(arg.data());
  pointers.push_back(nullptr);
  ::execv(argv[0].c_str(), pointers.data());
  std::cerr << "fdcosim: error: cannot start " << argv[0] << ": " << std::strerror(errno) << std::endl;
  return 1;
}

/// Replaces this process with the Python tool `script` of share/fdcosim/
/// under Debian's python3, telling it to run with the fdcosim of `bin_dir`.
int exec_tool(const std::filesystem::path& bin_dir, const std::string& script, const std::string& what,
              const std::vector<std::string>& args) {
  const std::filesystem::path program = tool_script(bin_dir, script);
  if (!std::filesystem::exists(program)) {
    std::cerr << "fdcosim: error: the " << what << " script " << program.string() << " is missing (build the project)"
              << std::endl;
    return 1;
  }
  const std::string launcher = (bin_dir / "fdcosim").string();
  std::vector<std::string> argv = {FDCOSIM_PYTHON, program.string(), "--fdcosim", launcher};
  argv.insert(argv.end(), args.begin(), args.end());
  return exec_program(std::move(argv));
}

/// The [dem] scene of a case, "" when it has none or cannot be read (the
/// triaxial calibration then says what is wrong with it, as it always did).
std::string dem_scene(const std::filesystem::path& case_path) {
  try {
    const casefile::CaseFile file = casefile::CaseFile::load(case_path);
    const auto dem = file.root().optional_section("dem");
    if (!dem || !dem->has("scene")) return "";
    return dem->text("scene", "", {}, "the DEM scene");
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

int run_study(const std::filesystem::path& bin_dir, const std::vector<std::string>& args) {
  return exec_tool(bin_dir, "study.py", "study", args);
}

int run_calibration(const std::filesystem::path& bin_dir, const std::vector<std::string>& args) {
  const bool help = !args.empty() && (args[0] == "--help" || args[0] == "-h");
  if (help)
    std::cout << "fdcosim calibrate CASE ...: by the case's [dem] scene:\n"
                 "  \"pullout\"   the interface friction matched to a target peak pull force\n"
                 "               (tools/calibrate_interface.py; fdcosim calibrate PULLOUT_CASE --help):\n"
                 "               fdcosim calibrate CASE --target-peak-force N [--key KEY] [--set KEY=VALUE ...]\n"
                 "               [--tolerance 0.02] [--bounds 15,45] [--max-runs 8] [--out DIR] [--stage-cache DIR]\n"
                 "  \"triaxial\"  the DEM micro-parameters against target macro properties (fdcosim-calibrate):\n\n"
              << std::flush;
  if (!args.empty() && !help && dem_scene(args[0]) == "pullout")
    return exec_tool(bin_dir, "calibrate_interface.py", "calibration", args);
  // One program per job: the triaxial calibration search lives in fdcosim-calibrate.
  std::vector<std::string> argv = {(bin_dir / "fdcosim-calibrate").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return exec_program(std::move(argv));
}

int check_case(const RunOptions& options) {
  const ResolvedCase resolved(options.case_path, options.overrides);
  if (!options.overrides.empty())
    std::cout << "fdcosim: overrides applied: " << describe_overrides(options.overrides) << std::endl;
  return check_resolved(resolved, options.bin_dir, std::cout);
}

}  // namespace fdcosim::launcher
