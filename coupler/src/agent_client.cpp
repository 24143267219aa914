#include "fdcosim/launcher/agent_client.hpp"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <zmq_addon.hpp>

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/launcher/agent_wire.hpp"

namespace fdcosim::launcher {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Whether `path` holds exactly the bytes whose CRC-32 is `crc` (a shared
/// file system: the file is already there, and must not be rewritten onto itself).
bool same_file(const std::filesystem::path& path, const std::string& crc, std::size_t bytes) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error) || std::filesystem::file_size(path, error) != bytes) return false;
  return std::to_string(common::file_crc32(path)) == crc;
}

}  // namespace

RemoteProcess::RemoteProcess(AgentConnection& agent, std::string id, std::string name)
    : agent_(agent), id_(std::move(id)), name_(std::move(name)) {}

std::optional<int> RemoteProcess::poll_exit() { return status_; }

void RemoteProcess::signal(int number) {
  if (!status_) agent_.send({"signal", id_, std::to_string(number)});
}

std::vector<std::pair<std::string, bool>> RemoteProcess::take_lines() {
  std::vector<std::pair<std::string, bool>> lines;
  lines.swap(lines_);
  return lines;
}

AgentConnection::AgentConnection(std::string endpoint, std::optional<protocol::ClientKeys> curve)
    : endpoint_(std::move(endpoint)), socket_(context_, zmq::socket_type::dealer), curve_(curve.has_value()) {
  socket_.set(zmq::sockopt::linger, 1000);
  if (curve) {
    socket_.set(zmq::sockopt::curve_serverkey, curve->coupler_public_key);  // here: the agent's public key
    socket_.set(zmq::sockopt::curve_publickey, curve->public_key);
    socket_.set(zmq::sockopt::curve_secretkey, curve->secret_key);
  }
  socket_.connect(endpoint_);
  last_heard_ = last_ping_ = Clock::now();
}

void AgentConnection::send(const std::vector<std::string>& frames) {
  std::vector<zmq::message_t> parts;
  for (const std::string& frame : frames) parts.emplace_back(frame.data(), frame.size());
  zmq::send_multipart(socket_, parts);
}

std::optional<std::vector<std::string>> AgentConnection::receive(std::chrono::milliseconds wait) {
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&item, 1, wait) <= 0) return std::nullopt;
  std::vector<zmq::message_t> parts;
  if (!zmq::recv_multipart(socket_, std::back_inserter(parts), zmq::recv_flags::dontwait)) return std::nullopt;
  last_heard_ = Clock::now();
  std::vector<std::string> frames;
  for (const auto& part : parts) frames.push_back(part.to_string());
  if (frames.empty()) return std::nullopt;
  return frames;
}

void AgentConnection::dispatch(const std::vector<std::string>& frames) {
  const std::string& kind = frames[0];
  if (frames.size() < 2) return;  // pong
  const auto it = processes_.find(frames[1]);
  if (it == processes_.end()) return;
  RemoteProcess& process = *it->second;
  if ((kind == "out" || kind == "err") && frames.size() == 3) process.lines_.emplace_back(frames[2], kind == "err");
  if (kind == "exit" && frames.size() == 4) {
    process.status_ = std::stoi(frames[2]);
    process.description_ = frames[3] + " (on the host of " + endpoint_ + ")";
  }
}

void AgentConnection::pump() {
  if (lost_) return;
  while (auto frames = receive(std::chrono::milliseconds(0))) dispatch(*frames);
  if (seconds_since(last_ping_) > agent_ping_interval) {
    last_ping_ = Clock::now();
    send({"ping"});
  }
  if (seconds_since(last_heard_) > agent_silence_limit) {
    lost_ = true;
    for (auto& [id, process] : processes_)
      if (!process->status_) {
        process->status_ = 255;
        process->description_ = "its host was lost: the agent at " + endpoint_ + " has been silent for " +
                                std::to_string(static_cast<int>(seconds_since(last_heard_))) +
                                " s (link cut or host down); its results since the last copy are there, not here";
      }
  }
}

std::vector<std::string> AgentConnection::wait_for(const std::string& kind, const std::string& id, double seconds) {
  const auto begin = Clock::now();
  while (seconds_since(begin) < seconds) {
    if (seconds_since(last_ping_) > agent_ping_interval) {
      last_ping_ = Clock::now();
      send({"ping"});
    }
    auto frames = receive(std::chrono::milliseconds(100));
    if (!frames) continue;
    if ((*frames)[0] == kind && frames->size() >= 2 && (*frames)[1] == id) return *frames;
    if ((*frames)[0] == "refused" && frames->size() == 3 && (*frames)[1] == id)
      throw std::runtime_error("the agent at " + endpoint_ + " refused: " + (*frames)[2]);
    if ((*frames)[0] == "file") {
      held_.push_back(std::move(*frames));
      continue;
    }
    dispatch(*frames);
  }
  throw std::runtime_error("no fdcosim-agent answers at " + endpoint_ + " (waited " +
                           std::to_string(static_cast<int>(seconds)) +
                           " s): start one on that host with `fdcosim-agent --listen " + endpoint_ + "`" +
                           (curve_ ? " and, as the case has [coupling.security] curve = true, --secret-key that "
                                     "solver's secret key and --authorized-key the coupler's public key"
                                   : ""));
}

bool AgentConnection::answers(double seconds) {
  send({"ping"});
  const auto begin = Clock::now();
  while (seconds_since(begin) < seconds)
    if (const auto frames = receive(std::chrono::milliseconds(50))) {
      if ((*frames)[0] == "pong") return true;
      dispatch(*frames);
    }
  return false;
}

RemoteProcess& AgentConnection::start(const std::vector<std::string>& argv, const std::string& name) {
  const std::string id = std::to_string(next_id_++);
  auto process = std::make_unique<RemoteProcess>(*this, id, name);
  RemoteProcess& ref = *process;
  processes_.emplace(id, std::move(process));
  send({"run", id, nlohmann::json(argv).dump()});
  wait_for("started", id, 10.0);
  return ref;
}

std::size_t AgentConnection::fetch(const std::filesystem::path& remote_folder, const std::filesystem::path& local_folder) {
  const std::string id = std::to_string(next_id_++);
  send({"fetch", id, remote_folder.string()});
  std::size_t copied = 0;
  const auto handle = [&](const std::vector<std::string>& frames) {
    if (frames.size() != 5 || frames[1] != id) return;
    const std::filesystem::path local = local_folder / frames[2];
    if (same_file(local, frames[3], frames[4].size())) return;
    std::filesystem::create_directories(local.parent_path());
    common::write_file_atomically(local, frames[4]);
    ++copied;
  };
  wait_for("fetched", id, 120.0);  // the files before it are held, in order
  for (; !held_.empty(); held_.pop_front()) handle(held_.front());
  return copied;
}

std::size_t AgentConnection::put(const std::filesystem::path& local_folder, const std::filesystem::path& remote_folder,
                                 const std::filesystem::path& only) {
  const std::string id = std::to_string(next_id_++);
  std::size_t sent = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(local_folder, error)) {
    if (!entry.is_regular_file()) continue;
    if (!only.empty() && entry.path().lexically_relative(local_folder) != only) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    send({"put", id, (remote_folder / std::filesystem::relative(entry.path(), local_folder)).string(),
          std::to_string(common::file_crc32(entry.path())), bytes});
    ++sent;
  }
  send({"put-done", id, std::to_string(sent)});
  wait_for("stored", id, 120.0);
  return sent;
}

}  // namespace fdcosim::launcher
