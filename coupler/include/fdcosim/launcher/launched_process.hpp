// What the supervisor watches: a process it started on this host
// (ChildProcess, output through pipes) or through an agent on another host
// (RemoteProcess, output through the agent's messages), or one a user
// starts by hand (ManualProcess).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fdcosim::launcher {

class LaunchedProcess {
 public:
  virtual ~LaunchedProcess() = default;
  virtual const std::string& name() const = 0;
  /// The pipes of a local process (-1: none, or closed).
  virtual int stdout_fd() const { return -1; }
  virtual int stderr_fd() const { return -1; }
  virtual void close_stdout() {}
  virtual void close_stderr() {}
  /// Non-blocking: the exit status once the process has ended.
  virtual std::optional<int> poll_exit() = 0;
  bool running() { return !poll_exit(); }
  virtual void signal(int number) = 0;
  /// "exit status 3", "killed by signal 9 (Killed)", "its host was lost ...".
  virtual std::string describe_exit() const = 0;
  /// Output lines that came by another way than the pipes (a remote
  /// process's), each with whether it was on stderr; taken once.
  virtual std::vector<std::pair<std::string, bool>> take_lines() { return {}; }
};

}  // namespace fdcosim::launcher
