#include "fdcosim/launcher/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace fdcosim::launcher {

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv, pid_t process_group,
                           const std::vector<std::string>& environment)
    : name_(std::move(name)) {
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0)
    throw std::runtime_error("cannot create pipes for " + name_);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // The child's environment, made before fork (nothing may allocate after it).
  std::vector<char*> env;
  for (char** e = environ; e && *e; ++e) env.push_back(*e);
  for (const auto& e : environment) env.push_back(const_cast<char*>(e.c_str()));
  env.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("cannot fork for " + name_ + ": " + std::strerror(errno));
  if (pid_ == 0) {
    // Child: only async-signal-safe calls until exec.
    ::setpgid(0, process_group);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // no orphan if the launcher dies
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::execve(args[0], args.data(), env.data());
    const char message[] = "fdcosim: cannot execute the program\n";
    (void)!::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::setpgid(pid_, process_group == 0 ? pid_ : process_group);  // also here: no race with the first signal
  ::close(out[1]);
  ::close(err[1]);
  out_fd_ = out[0];
  err_fd_ = err[0];
}

ChildProcess::~ChildProcess() {
  if (!status_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  close_stdout();
  close_stderr();
}

void ChildProcess::close_stdout() {
  if (out_fd_ >= 0) ::close(out_fd_);
  out_fd_ = -1;
}

void ChildProcess::close_stderr() {
  if (err_fd_ >= 0) ::close(err_fd_);
  err_fd_ = -1;
}

std::optional<int> ChildProcess::poll_exit() {
  if (status_) return status_;
  int raw = 0;
  if (::waitpid(pid_, &raw, WNOHANG) == pid_) {
    raw_status_ = raw;
    status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  }
  return status_;
}

void ChildProcess::signal(int number) {
  if (!status_) ::kill(pid_, number);
}

std::string ChildProcess::describe_exit() const {
  if (!status_) return "still running";
  if (WIFSIGNALED(raw_status_))
    return "killed by signal " + std::to_string(WTERMSIG(raw_status_)) + " (" + ::strsignal(WTERMSIG(raw_status_)) + ")";
  return "exit status " + std::to_string(*status_);
}

int run_to_end(const std::vector<std::string>& argv, std::string& output) {
  ChildProcess child(std::filesystem::path(argv[0]).filename().string(), argv, 0);
  std::vector<pollfd> fds = {{child.stdout_fd(), POLLIN, 0}, {child.stderr_fd(), POLLIN, 0}};
  while (fds[0].fd >= 0 || fds[1].fd >= 0) {
    ::poll(fds.data(), fds.size(), 1000);
    for (auto& fd : fds) {
      if (fd.fd < 0 || !(fd.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buffer[4096];
      const ssize_t n = ::read(fd.fd, buffer, sizeof buffer);
      if (n <= 0)
        fd.fd = -1;
      else
        output.append(buffer, static_cast<std::size_t>(n));
    }
  }
  while (child.running()) ::usleep(10000);
  return *child.poll_exit();
}

}  // namespace fdcosim::launcher
