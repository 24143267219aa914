// fdcosim-coupler: the coupler process. See coupler/README.md for the
// command-line contract; `fdcosim run` starts it for coupled cases.
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/coupler/coupler.hpp"
#include "fdcosim/coupler/endpoints.hpp"
#include "fdcosim/coupler/replay.hpp"

namespace {

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted = true; }

const char* usage =
    "usage: fdcosim-coupler --case CASE [--endpoint EP] [--out DIR] [--resume CHECKPOINT]\n"
    "       fdcosim-coupler --check CASE\n"
    "       fdcosim-coupler --keygen DIR\n"
    "       fdcosim-coupler --replay TRACE.h5 --role fe|dem [--endpoint EP] [--timeout S] [--tolerance X]\n"
    "\n"
    "Couples fdcosim-fe and fdcosim-dem: binds one ZeroMQ ROUTER endpoint (default\n"
    "ipc in the output folder, or [coupling] endpoint, e.g. tcp://10.0.0.5:5555, the\n"
    "coupler host's own address, for solvers on other hosts), waits for both, picks the coupling step and relays\n"
    "interface positions and forces step by step. Prints \"@listening ENDPOINT\" once\n"
    "bound and \"@progress ...\" lines on stdout; errors go to stderr, exit status 1.\n"
    "\n"
    "  --case CASE       case folder holding case.toml, or a .toml file\n"
    "  --endpoint EP     bind EP instead of the case's endpoint\n"
    "  --out DIR         output folder (default: the case's [output] dir)\n"
    "  --resume FOLDER   continue from this complete checkpoint folder (DIR/checkpoints/step-N;\n"
    "                    `fdcosim run CASE --resume` finds and checks it)\n"
    "  --check CASE      validate [case], [coupling], [output] and exit\n"
    "  --keygen DIR      make CurveZMQ keys for the coupler, the fe and the dem in DIR\n"
    "                    (NAME.public, NAME.secret, authorized/) and print the\n"
    "                    [coupling.security] lines that use them\n"
    "  --replay TRACE    replay a recorded trace.h5 to one live solver (--role)\n"
    "  --tolerance X     with --replay: exit 1 if the solver differs by more than X\n"
    "  --help, --version\n";

struct Arguments {
  std::string case_path, endpoint, out, check, replay, role, tolerance, resume, keygen;
  double timeout = 10.0;
};

Arguments parse(int argc, char** argv) {
  Arguments a;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw std::runtime_error(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage;
      std::exit(0);
    } else if (arg == "--version") {
      std::cout << "fdcosim-coupler " << FDCOSIM_VERSION << " (protocol " << fdcosim::protocol::protocol_version << ")\n";
      std::exit(0);
    } else if (arg == "--case") {
      a.case_path = value(i);
    } else if (arg == "--endpoint") {
      a.endpoint = value(i);
    } else if (arg == "--out") {
      a.out = value(i);
    } else if (arg == "--resume") {
      a.resume = value(i);
    } else if (arg == "--check") {
      a.check = value(i);
    } else if (arg == "--keygen") {
      a.keygen = value(i);
    } else if (arg == "--replay") {
      a.replay = value(i);
    } else if (arg == "--role") {
      a.role = value(i);
    } else if (arg == "--timeout") {
      a.timeout = std::stod(value(i));
    } else if (arg == "--tolerance") {
      a.tolerance = value(i);
    } else {
      throw std::runtime_error("unknown argument " + arg + " (see --help)");
    }
  }
  return a;
}

int replay(const Arguments& a) {
  const auto role = fdcosim::protocol::parse_role(a.role);
  if (!role || *role == fdcosim::protocol::Role::coupler) throw std::runtime_error("--replay needs --role fe or --role dem");
  zmq::context_t context(1);
  fdcosim::coupler::Replayer replayer(context, a.replay, *role, a.timeout);
  const std::string endpoint = replayer.bind(a.endpoint.empty() ? "tcp://127.0.0.1:*" : a.endpoint);
  std::cout << "@listening " << endpoint << std::endl;
  const auto report = replayer.run();
  std::cout << "replay: " << report.n_steps << " steps, max |difference| = " << report.max_abs_difference
            << " (relative " << report.max_relative_difference << ")"
            << (report.worst.empty() ? "" : " at " + report.worst) << std::endl;
  if (!a.tolerance.empty() && report.max_abs_difference > std::stod(a.tolerance)) {
    std::cerr << "fdcosim-coupler: error: replay differs by " << report.max_abs_difference << " > tolerance "
              << a.tolerance << std::endl;
    return 1;
  }
  return 0;
}

int couple(const Arguments& a) {
  using namespace fdcosim;
  const casefile::CaseFile file = casefile::CaseFile::load(a.case_path);
  const casefile::Section root = file.root();
  const coupler::CaseSettings case_settings = coupler::read_case_settings(root);
  coupler::CouplerConfig config;
  config.coupling = coupler::read_coupling_settings(root, true);
  config.coupling.security = protocol::read_security_settings(file);
  config.participants = case_settings.participants;
  const std::filesystem::path out = a.out.empty() ? case_settings.output_dir : std::filesystem::path(a.out);
  std::filesystem::create_directories(out);
  config.output_dir = out.string();
  config.trace_path = out / "trace.h5";
  config.progress = &std::cout;
  config.interrupted = &interrupted;
  config.checkpoint = coupler::read_checkpoint_settings(root);
  config.checkpoint_root = out / "checkpoints";
  config.case_file = file.file();
  config.resume_from = a.resume;
  std::string endpoint = a.endpoint.empty() ? config.coupling.endpoint : a.endpoint;
  if (endpoint.empty()) endpoint = coupler::default_endpoint(out);
  zmq::context_t context(1);
  coupler::Coupler coupler(context, config);
  std::cout << "@listening " << coupler.bind(endpoint) << std::endl;
  coupler.run();
  return 0;
}

int check(const std::string& path) {
  using namespace fdcosim;
  const casefile::CaseFile file = casefile::CaseFile::load(path);
  const casefile::Section root = file.root();
  const auto case_settings = coupler::read_case_settings(root);
  const bool coupled = case_settings.has(protocol::Role::fe) && case_settings.has(protocol::Role::dem);
  coupler::read_coupling_settings(root, coupled);
  protocol::read_security_settings(file);
  coupler::read_checkpoint_settings(root);
  std::cout << file.file().string() << ": [case], [coupling], [checkpoint], [output] are valid" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const Arguments a = parse(argc, argv);
    if (!a.check.empty()) return check(a.check);
    if (!a.keygen.empty()) {
      std::cout << fdcosim::protocol::make_key_set(a.keygen);
      return 0;
    }
    if (!a.replay.empty()) return replay(a);
    if (a.case_path.empty()) throw std::runtime_error("nothing to do: give --case CASE, --check CASE or --replay TRACE");
    return couple(a);
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-coupler: error: " << error.what() << std::endl;
    return 1;
  }
}
