// A process the launcher starts: its stdout and stderr come back through
// pipes, it dies with the launcher (PR_SET_PDEATHSIG), and all children of
// one run share one process group so a signal reaches them all.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

#include "fdcosim/launcher/launched_process.hpp"

namespace fdcosim::launcher {

class ChildProcess final : public LaunchedProcess {
 public:
  /// Starts argv[0] (a path). `process_group` 0 makes this child the leader
  /// of a new group; otherwise it joins that group. The child has this
  /// process's environment with `environment` ("NAME=VALUE") added.
  ChildProcess(std::string name, const std::vector<std::string>& argv, pid_t process_group,
               const std::vector<std::string>& environment = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const override { return name_; }
  pid_t pid() const { return pid_; }
  int stdout_fd() const override { return out_fd_; }
  int stderr_fd() const override { return err_fd_; }
  void close_stdout() override;
  void close_stderr() override;

  /// Non-blocking: the exit status once the process has ended (128 + signal
  /// if a signal ended it).
  std::optional<int> poll_exit() override;
  void signal(int number) override;
  /// "exit status 3" / "killed by signal 9 (Killed)".
  std::string describe_exit() const override;

 private:
  std::string name_;
  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::optional<int> status_;
  int raw_status_ = 0;
};

/// Runs argv[0] (a path) to its end in a new process group; returns its exit
/// status and appends all it printed (stdout and stderr) to `output`.
int run_to_end(const std::vector<std::string>& argv, std::string& output);

}  // namespace fdcosim::launcher
