#include "fdcosim/launcher/agent.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>
#include <zmq_addon.hpp>

#include "fdcosim/common/durable_file.hpp"
#include "fdcosim/coupler/curve_guard.hpp"
#include "fdcosim/launcher/agent_wire.hpp"
#include "fdcosim/launcher/child_process.hpp"
#include "fdcosim/launcher/mpi_command.hpp"

namespace fdcosim::launcher {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// One process run for a launcher, with its partial output lines.
struct Job {
  std::string id;
  std::unique_ptr<ChildProcess> child;
  std::string out_partial, err_partial;
  bool exit_sent = false;
  bool under_mpi = false;  // an MPIEXEC that stops its ranks itself on SIGTERM
};

/// Seconds between the SIGTERM and the SIGKILL of a job: mpirun stops its
/// ranks (SIGTERM, then SIGKILL about 2 s later with Open MPI 4.1), which
/// lead process groups of their own, so a SIGKILL of mpirun before then
/// would leave them running (the launcher waits as long, supervisor.cpp).
double kill_delay(const Job& job) { return job.under_mpi ? 10.0 : 3.0; }

/// A launcher connected to this agent.
struct Client {
  std::string routing_id;
  Clock::time_point last_heard = Clock::now();
  std::map<std::string, Job> jobs;
  std::optional<Clock::time_point> stopping_since;  // silent: its jobs are being stopped
  std::set<std::filesystem::path> output_folders;     // the --out of its jobs: what it may fetch
};

class Agent {
 public:
  explicit Agent(const AgentOptions& options)
      : options_(options), log_(options.log ? *options.log : std::cerr), socket_(context_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::router_mandatory, 1);
    socket_.set(zmq::sockopt::linger, 1000);
    if (options.curve) guard_ = std::make_unique<coupler::CurveGuard>(context_, socket_, *options.curve);
    try {
      socket_.bind(options.listen);
    } catch (const zmq::error_t& error) {
      throw std::runtime_error("cannot bind " + options.listen + ": " + error.what());
    }
    log_ << "fdcosim-agent: listening on " << socket_.get(zmq::sockopt::last_endpoint) << ", running the fdcosim "
         << "programs of " << options.bin_dir.string()
         << (options.curve ? ", CurveZMQ on: " + std::to_string(options.curve->authorized.size()) +
                                 " authorized launcher key(s)"
                           : std::string(", no CurveZMQ: whoever reaches the port can start the solvers here"))
         << std::endl;
  }

  int serve() {
    while (!(options_.stop && options_.stop->load())) {
      std::vector<zmq::pollitem_t> items{{socket_.handle(), 0, ZMQ_POLLIN, 0}};
      if (guard_) {
        items.push_back(guard_->zap_item());
        items.push_back(guard_->monitor_item());
      }
      const std::size_t first_output = items.size();
      struct Owner {
        Client* client;
        Job* job;
        bool is_error;
      };
      std::vector<Owner> owners;
      for (auto& [id, client] : clients_)
        for (auto& [job_id, job] : client.jobs)
          for (bool is_error : {false, true}) {
            const int fd = is_error ? job.child->stderr_fd() : job.child->stdout_fd();
            if (fd < 0) continue;
            items.push_back({nullptr, fd, ZMQ_POLLIN, 0});
            owners.push_back({&client, &job, is_error});
          }
      try {
        zmq::poll(items.data(), items.size(), std::chrono::milliseconds(100));
      } catch (const zmq::error_t& error) {
        if (error.num() != EINTR) throw;
        continue;
      }
      if (guard_ && (items[1].revents & ZMQ_POLLIN)) guard_->serve(log_);
      if (guard_ && (items[2].revents & ZMQ_POLLIN)) guard_->read_monitor(log_);
      for (std::size_t k = first_output; k < items.size(); ++k)
        if (items[k].revents & (ZMQ_POLLIN | ZMQ_POLLERR))
          read_output(*owners[k - first_output].client, *owners[k - first_output].job,
                      owners[k - first_output].is_error);
      for (int n = 0; n < 64; ++n) {
        std::vector<zmq::message_t> parts;
        if (!zmq::recv_multipart(socket_, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
        on_message(parts);
      }
      watch();
    }
    // Stopped: every job gets SIGTERM and its kill delay to end before the
    // jobs' destructors kill what is left.
    const auto stopping = Clock::now();
    for (auto& [id, client] : clients_)
      for (auto& [job_id, job] : client.jobs) job.child->signal(SIGTERM);
    for (auto& [id, client] : clients_)
      for (auto& [job_id, job] : client.jobs)
        while (job.child->running() && seconds_since(stopping) < kill_delay(job)) ::usleep(20000);
    return 0;
  }

 private:
  Client* client_of(const std::string& routing_id) {
    for (auto& [id, client] : clients_)
      if (client.routing_id == routing_id) return &client;
    return nullptr;
  }

  void send(const Client& client, std::vector<std::string> frames) {
    std::vector<zmq::message_t> parts;
    parts.emplace_back(client.routing_id.data(), client.routing_id.size());
    for (const std::string& frame : frames) parts.emplace_back(frame.data(), frame.size());
    try {
      zmq::send_multipart(socket_, parts);
    } catch (const zmq::error_t&) {
      // The launcher is gone; its silence stops its jobs (watch()).
    }
  }

  Job* job_of(Client& client, const std::string& id) {
    const auto it = client.jobs.find(id);
    return it == client.jobs.end() ? nullptr : &it->second;
  }

  void on_message(std::vector<zmq::message_t>& parts) {
    if (parts.size() < 2) return;
    const std::string routing_id = parts[0].to_string();
    std::vector<std::string> frames;
    for (std::size_t k = 1; k < parts.size(); ++k) frames.push_back(parts[k].to_string());
    Client* client = client_of(routing_id);
    if (!client) {
      client = &clients_[routing_id];
      client->routing_id = routing_id;
      log_ << "fdcosim-agent: a launcher connected" << std::endl;
    }
    client->last_heard = Clock::now();
    const std::string& kind = frames[0];
    if (kind == "ping") return send(*client, {"pong"});
    if (kind == "run" && frames.size() == 3) return start_job(*client, frames[1], frames[2]);
    if (kind == "signal" && frames.size() == 3) {
      if (Job* job = job_of(*client, frames[1])) job->child->signal(std::stoi(frames[2]));
      return;
    }
    if (kind == "fetch" && frames.size() == 3) return send_files(*client, frames[1], frames[2]);
    if (kind == "put" && frames.size() == 5) return store_file(frames[2], frames[3], frames[4]);
    if (kind == "put-done" && frames.size() == 3) return send(*client, {"stored", frames[1], frames[2]});
    log_ << "fdcosim-agent: ignored a message \"" << kind.substr(0, 32) << "\" with " << frames.size() << " frames"
         << std::endl;
  }

  void start_job(Client& client, const std::string& id, const std::string& argv_json) {
    std::vector<std::string> argv;
    try {
      argv = nlohmann::json::parse(argv_json).get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception& error) {
      return send(client, {"refused", id, std::string("the command is not a JSON array of strings: ") + error.what()});
    }
    const auto& allowed = agent_programs();
    std::string name;
    if (!argv.empty() && std::find(allowed.begin(), allowed.end(), argv[0]) != allowed.end()) {
      name = argv[0];
      argv[0] = (options_.bin_dir / name).string();
    } else {
      // The DEM on several ranks ([dem] ranks): exactly MPIEXEC -np N
      // [options] fdcosim-dem ARGS, run with this host's options.
      std::string why;
      const bool mpi_form = argv.size() > 1 && argv[1] == "-np";
      std::optional<MpiRequest> request = parse_mpi_command_line(argv, {"fdcosim-dem"}, why);
      if (request && !find_program_on_path(request->mpiexec))
        why = request->mpiexec + " is not found on this host's PATH";
      if (!request || !why.empty()) {
        const std::string reason = mpi_form ? why
                                            : "runs only fdcosim-fe, fdcosim-dem and fdcosim-coupler (fdcosim-dem "
                                              "also under mpirun -np N), not \"" +
                                                  (argv.empty() ? std::string() : argv[0]) + "\"";
        log_ << "fdcosim-agent: refused a command: " << reason << std::endl;
        return send(client, {"refused", id, reason});
      }
      name = request->solver_argv[0];
      request->solver_argv[0] = (options_.bin_dir / name).string();
      argv = mpi_command_line(*request, probe_mpi_host(request->mpiexec));
    }
    for (std::size_t k = 1; k + 1 < argv.size(); ++k)
      if (argv[k] == "--out") client.output_folders.insert(std::filesystem::absolute(argv[k + 1]).lexically_normal());
    Job job;
    job.id = id;
    job.under_mpi = argv[0] != (options_.bin_dir / name).string();
    try {
      job.child = std::make_unique<ChildProcess>(name, argv, 0);
    } catch (const std::exception& error) {
      return send(client, {"refused", id, error.what()});
    }
    log_ << "fdcosim-agent: started " << (argv[0] == (options_.bin_dir / name).string() ? name : argv[0] + " ... " + name)
         << " (pid " << job.child->pid() << ")" << std::endl;
    send(client, {"started", id, std::to_string(job.child->pid())});
    client.jobs.emplace(id, std::move(job));
  }

  void read_output(Client& owner, Job& job, bool is_error) {
    Client* client = &owner;
    char buffer[65536];
    const int fd = is_error ? job.child->stderr_fd() : job.child->stdout_fd();
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    std::string& partial = is_error ? job.err_partial : job.out_partial;
    const char* stream = is_error ? "err" : "out";
    if (n <= 0) {
      if (!partial.empty() && client) send(*client, {stream, job.id, partial});
      partial.clear();
      is_error ? job.child->close_stderr() : job.child->close_stdout();
      return;
    }
    partial.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t at; (at = partial.find('\n')) != std::string::npos;) {
      if (client) send(*client, {stream, job.id, partial.substr(0, at)});
      partial.erase(0, at + 1);
    }
  }

  void send_files(Client& client, const std::string& id, const std::string& folder) {
    std::size_t count = 0;
    std::error_code error;
    if (!client.output_folders.count(std::filesystem::absolute(folder).lexically_normal())) {
      log_ << "fdcosim-agent: refused to send " << folder << ": not the output folder of a process it ran" << std::endl;
      return send(client, {"fetched", id, "0"});
    }
    if (std::filesystem::is_directory(folder, error))
      for (const auto& entry : std::filesystem::recursive_directory_iterator(folder, error)) {
        if (!entry.is_regular_file()) continue;
        const std::filesystem::path path = entry.path();
        std::ifstream in(path, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        send(client, {"file", id, std::filesystem::relative(path, folder).string(),
                      std::to_string(common::file_crc32(path)), bytes});
        ++count;
      }
    send(client, {"fetched", id, std::to_string(count)});
  }

  /// A file the launcher sends (the case, a stage folder a participant here
  /// reads), written only if this host lacks it: an agent never overwrites.
  void store_file(const std::filesystem::path& path, const std::string& crc, const std::string& bytes) {
    std::error_code error;
    if (std::filesystem::exists(path, error)) {
      if (std::filesystem::file_size(path, error) != bytes.size() || std::to_string(common::file_crc32(path)) != crc)
        log_ << "fdcosim-agent: kept " << path.string() << ", which differs from the launcher's copy" << std::endl;
      return;
    }
    std::filesystem::create_directories(path.parent_path(), error);
    common::write_file_atomically(path, bytes);
  }

  void watch() {
    for (auto it = clients_.begin(); it != clients_.end();) {
      Client& client = it->second;
      for (auto& [id, job] : client.jobs) {
        const auto status = job.child->poll_exit();
        if (status && !job.exit_sent && job.child->stdout_fd() < 0 && job.child->stderr_fd() < 0) {
          send(client, {"exit", id, std::to_string(*status), job.child->describe_exit()});
          job.exit_sent = true;
          log_ << "fdcosim-agent: " << job.child->name() << " ended: " << job.child->describe_exit() << std::endl;
        }
      }
      const bool running = std::any_of(client.jobs.begin(), client.jobs.end(),
                                       [](auto& j) { return j.second.child->running(); });
      if (seconds_since(client.last_heard) > agent_silence_limit && running) {
        if (!client.stopping_since) {
          log_ << "fdcosim-agent: the launcher has been silent for " << seconds_since(client.last_heard)
               << " s: stopping what it started here" << std::endl;
          client.stopping_since = Clock::now();
          for (auto& [id, job] : client.jobs) job.child->signal(SIGTERM);
        } else {
          for (auto& [id, job] : client.jobs)
            if (seconds_since(*client.stopping_since) > kill_delay(job)) job.child->signal(SIGKILL);
        }
      }
      // A launcher silent for long with nothing running is forgotten.
      if (!running && seconds_since(client.last_heard) > 60.0)
        it = clients_.erase(it);
      else
        ++it;
    }
  }

  const AgentOptions& options_;
  std::ostream& log_;
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::unique_ptr<coupler::CurveGuard> guard_;
  std::map<std::string, Client> clients_;
};

}  // namespace

int run_agent(const AgentOptions& options) {
  Agent agent(options);
  return agent.serve();
}

}  // namespace fdcosim::launcher
