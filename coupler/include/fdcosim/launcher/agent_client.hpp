// The launcher's side of an fdcosim-agent (agent_wire.hpp): one connection
// per agent endpoint, the processes it runs there, and the files it sends
// back (a remote participant's results) or receives (the stage folders it
// reads).
#pragma once

#include <chrono>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fdcosim/launcher/launched_process.hpp"
#include "fdcosim/protocol/link_security.hpp"

namespace fdcosim::launcher {

class AgentConnection;

/// A process an agent runs for this launcher.
class RemoteProcess final : public LaunchedProcess {
 public:
  RemoteProcess(AgentConnection& agent, std::string id, std::string name);
  const std::string& name() const override { return name_; }
  std::optional<int> poll_exit() override;
  void signal(int number) override;
  std::string describe_exit() const override { return description_; }
  std::vector<std::pair<std::string, bool>> take_lines() override;

 private:
  friend class AgentConnection;
  AgentConnection& agent_;
  std::string id_, name_;
  std::vector<std::pair<std::string, bool>> lines_;
  std::optional<int> status_;
  std::string description_ = "still running";
};

class AgentConnection {
 public:
  /// `endpoint`: tcp://HOST:PORT of an fdcosim-agent; `curve`: this
  /// launcher's key pair and the agent's public key (none: plain). Nothing
  /// is sent yet.
  explicit AgentConnection(std::string endpoint, std::optional<protocol::ClientKeys> curve = std::nullopt);
  const std::string& endpoint() const { return endpoint_; }

  /// Runs `argv` (a program name of the agent's bin folder, then its
  /// arguments) there. Throws std::runtime_error when the agent refuses or
  /// does not answer within 10 s (the message says how to start one).
  RemoteProcess& start(const std::vector<std::string>& argv, const std::string& name);
  /// Handles what has arrived (output lines, exits), pings, and marks every
  /// process lost once the agent has been silent past agent_silence_limit.
  void pump();
  /// Copies the files of `remote_folder` there into `local_folder` here
  /// (those with another CRC-32 than the local copy, or missing here).
  /// Returns the number copied.
  std::size_t fetch(const std::filesystem::path& remote_folder, const std::filesystem::path& local_folder);
  /// Sends the files of `local_folder` to `remote_folder` there (those it
  /// lacks or has with another CRC-32 are written); `only`: just that file
  /// of the folder.
  std::size_t put(const std::filesystem::path& local_folder, const std::filesystem::path& remote_folder,
                  const std::filesystem::path& only = {});
  bool lost() const { return lost_; }
  /// Whether the agent answers a ping within `seconds` (a wrong or missing
  /// CurveZMQ key never completes the handshake: no answer).
  bool answers(double seconds);

 private:
  friend class RemoteProcess;
  void send(const std::vector<std::string>& frames);
  std::optional<std::vector<std::string>> receive(std::chrono::milliseconds wait);
  void dispatch(const std::vector<std::string>& frames);
  std::vector<std::string> wait_for(const std::string& kind, const std::string& id, double seconds);

  std::string endpoint_;
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::map<std::string, std::unique_ptr<RemoteProcess>> processes_;
  std::deque<std::vector<std::string>> held_;  // file messages while waiting for something else
  std::chrono::steady_clock::time_point last_heard_, last_ping_;
  std::size_t next_id_ = 1;
  bool lost_ = false;
  bool curve_ = false;
};

}  // namespace fdcosim::launcher
