#include "coupled_run.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <sstream>
#include <thread>

namespace fdcosim::testing {

std::string to_string(Transport transport) {
  switch (transport) {
    case Transport::inproc: return "inproc";
    case Transport::ipc: return "ipc";
    case Transport::tcp: return "tcp";
  }
  return "?";
}

std::string endpoint_for(Transport transport) {
  static std::atomic<int> counter{0};
  const std::string name = "fdcosim-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  switch (transport) {
    case Transport::inproc: return "inproc://" + name;
    case Transport::ipc: return "ipc://" + (std::filesystem::temp_directory_path() / (name + ".ipc")).string();
    case Transport::tcp: return "tcp://127.0.0.1:*";
  }
  return "";
}

coupler::CouplingSettings test_coupling(coupler::Scheme scheme) {
  coupler::CouplingSettings coupling;
  coupling.scheme = scheme;
  coupling.n_steps = 20;
  coupling.timeout = 2.0;
  coupling.startup_timeout = 10.0;
  return coupling;
}

LiveCoupler::LiveCoupler(Transport transport, const coupler::CouplingSettings& coupling) {
  coupler::CouplerConfig config;
  config.coupling = coupling;
  config.log = &log_;
  config.progress = &progress_;
  coupler_ = std::make_unique<coupler::Coupler>(context_, config);
  endpoint_ = coupler_->bind(endpoint_for(transport));
  failure_ = std::async(std::launch::async, [this] {
    try {
      summary_ = coupler_->run();
    } catch (const coupler::CouplerFailure& failure) {
      return std::string(failure.what());
    }
    return std::string();
  });
}

bool LiveCoupler::wait_until_started(double seconds) const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!progress_flag_.written()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

LiveCoupler::~LiveCoupler() {
  if (failure_.valid()) failure_.wait();
}

CoupledRun run_coupled(Transport transport, const coupler::CouplingSettings& coupling, PeerScript fe, PeerScript dem,
                       const std::string& trace_path, const CheckpointPlan& checkpoints) {
  zmq::context_t context(1);
  coupler::CouplerConfig config;
  config.coupling = coupling;
  config.coupling.trace = !trace_path.empty();
  config.trace_path = trace_path;
  config.output_dir = "out";
  config.checkpoint = checkpoints.settings;
  config.checkpoint_root = checkpoints.root;
  config.case_file = checkpoints.case_file;
  config.resume_from = checkpoints.resume_from;
  std::ostringstream log;
  config.log = &log;
  coupler::Coupler coupler(context, config);
  const std::string endpoint = coupler.bind(endpoint_for(transport));
  fe.role = protocol::Role::fe;
  dem.role = protocol::Role::dem;
  fe.endpoint = dem.endpoint = endpoint;
  fe.context = dem.context = &context;
  auto fe_result = std::async(std::launch::async, run_scripted, fe);
  auto dem_result = std::async(std::launch::async, run_scripted, dem);
  CoupledRun run;
  const auto begin = std::chrono::steady_clock::now();
  try {
    run.summary = coupler.run();
  } catch (const coupler::CouplerFailure& failure) {
    run.failure = failure.what();
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  run.fe = fe_result.get();
  run.dem = dem_result.get();
  return run;
}

}  // namespace fdcosim::testing
