// fdcosim-calibrate: searches DEM micro-parameters so that the triaxial test
// of a case gives target macro properties (paper §3.2), with as few runs as
// it can (triaxial_calibration.hpp), printing the table of runs it made.
//
// Sample run (paper Table 2 -> Table 1):
//   fdcosim-calibrate cases/triaxial_frs --targets friction_angle=45,youngs_modulus=40e6
//     --params particle_modulus,friction_angle --out results/calibration
#include "fdcosim/dem/scenes/triaxial_calibration.hpp"
#include "fdcosim/dem/scenes/triaxial_case.hpp"
#include "fdcosim/dem/scenes/triaxial_output.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#ifndef FDCOSIM_VERSION
#define FDCOSIM_VERSION "unknown"
#endif

namespace {

using namespace fdcosim::dem;

constexpr const char* usage =
    "usage: fdcosim-calibrate CASE --targets NAME=VALUE[,...] --params NAME[,...] [options]\n"
    "\n"
    "Prepares the sample of CASE (a folder with case.toml whose [dem] scene is\n"
    "\"triaxial\") once, then runs its triaxial test repeatedly on that sample,\n"
    "changing the micro-parameters until the macro properties match the targets\n"
    "(Broyden quasi-Newton search, one target per parameter), and prints the\n"
    "table of runs.\n"
    "\n"
    "  --targets   friction_angle (peak, deg), youngs_modulus (Pa), poisson_ratio,\n"
    "              dilation_angle (deg), residual_friction_angle (deg)\n"
    "  --params    particle_modulus, friction_angle, rolling_coefficient, stiffness_ratio\n"
    "              (start values: the case's [dem.soil], paper Table 2 by default)\n"
    "  --tolerance NAME=VALUE[,...]  accepted miss per target (default: modulus 3 %\n"
    "              relative, angles 0.5 deg, poisson 0.02)\n"
    "  --max-runs N  at most N triaxial runs (default 8)\n"
    "  --final-axial-strain X  stop each test at X instead of the case's value (the\n"
    "              peak is reached by a few percent: a shorter test saves time; the\n"
    "              residual angle then refers to the shorter test)\n"
    "  --out DIR   write each run's summary.json and triaxial.h5 to DIR/run_K and\n"
    "              the table to DIR/calibration.csv\n"
    "  --help, --version\n"
    "\n"
    "Exit code 0 when a run met every target, 2 when the search ended without\n"
    "(the closest run is reported), 1 on an error.\n";

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator))
    if (!part.empty()) parts.push_back(part);
  return parts;
}

std::pair<std::string, double> name_value(const std::string& item, const std::string& option) {
  const auto equals = item.find('=');
  if (equals == std::string::npos) throw std::invalid_argument(option + ": expected NAME=VALUE, got '" + item + "'");
  const std::string value = item.substr(equals + 1);
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0')
    throw std::invalid_argument(option + ": '" + value + "' is not a number");
  return {item.substr(0, equals), number};
}

double& parameter_slot(SoilMicroParameters& soil, MicroParameter p) {
  switch (p) {
    case MicroParameter::particle_modulus: return soil.particle_modulus;
    case MicroParameter::friction_angle: return soil.friction_angle_deg;
    case MicroParameter::rolling_coefficient: return soil.rolling_coefficient;
    case MicroParameter::stiffness_ratio: return soil.stiffness_ratio;
  }
  return soil.particle_modulus;
}

std::string format_value(MicroParameter p, double v) {
  char text[32];
  if (p == MicroParameter::particle_modulus)
    std::snprintf(text, sizeof text, "%.4g MPa", v / 1e6);
  else
    std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

struct Options {
  std::filesystem::path case_path;
  std::vector<MicroParameter> parameters;
  std::vector<CalibrationTargetValue> targets;
  int max_runs = 8;
  double final_axial_strain = 0.0;  // 0: the case's
  std::filesystem::path out;
};

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::pair<std::string, double>> tolerances;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--targets") {
      for (const auto& item : split(next(), ',')) {
        const auto [name, value] = name_value(item, "--targets");
        const MacroTarget t = macro_target_from_name(name);
        o.targets.push_back({t, value, default_tolerance(t)});
      }
    } else if (arg == "--params") {
      for (const auto& name : split(next(), ',')) o.parameters.push_back(micro_parameter_from_name(name));
    } else if (arg == "--tolerance") {
      for (const auto& item : split(next(), ',')) tolerances.push_back(name_value(item, "--tolerance"));
    } else if (arg == "--max-runs") {
      o.max_runs = std::stoi(next());
      if (o.max_runs < 1) throw std::invalid_argument("--max-runs must be at least 1");
    } else if (arg == "--final-axial-strain") {
      o.final_axial_strain = std::stod(next());
      if (!(o.final_axial_strain > 0.005 && o.final_axial_strain <= 0.5))
        throw std::invalid_argument("--final-axial-strain must be in (0.005, 0.5]");
    } else if (arg == "--out") {
      o.out = next();
    } else if (!arg.empty() && arg[0] == '-') {
      throw std::invalid_argument("unknown option " + arg);
    } else if (o.case_path.empty()) {
      o.case_path = arg;
    } else {
      throw std::invalid_argument("one CASE only (got '" + o.case_path.string() + "' and '" + arg + "')");
    }
  }
  if (o.case_path.empty()) throw std::invalid_argument("no CASE given");
  if (o.targets.empty()) throw std::invalid_argument("no --targets given");
  if (o.parameters.empty()) throw std::invalid_argument("no --params given");
  for (const auto& [name, value] : tolerances) {
    const MacroTarget t = macro_target_from_name(name);
    bool found = false;
    for (auto& target : o.targets)
      if (target.target == t) {
        target.tolerance = value;
        found = true;
      }
    if (!found) throw std::invalid_argument("--tolerance: " + name + " is not a target");
  }
  return o;
}

int calibrate_case(const Options& o) {
  const auto file = fdcosim::casefile::CaseFile::load(o.case_path);
  TriaxialSettings base = read_triaxial_settings(file);
  if (o.final_axial_strain > 0.0) base.final_axial_strain = o.final_axial_strain;

  CalibrationSettings settings;
  settings.parameters = o.parameters;
  settings.targets = o.targets;
  settings.max_runs = o.max_runs;
  SoilMicroParameters start = base.soil;
  for (MicroParameter p : o.parameters) settings.initial_values.push_back(parameter_slot(start, p));

  std::ostringstream header;
  header << "run";
  for (MicroParameter p : o.parameters) header << "  " << name_of(p);
  header << "  | peak_phi_deg  E_MPa  nu  psi_deg  residual_phi_deg | wall_s  hit";
  bool header_printed = false;
  auto print_header = [&] {
    std::cout << "fdcosim-calibrate: " << o.case_path.string() << ", targets:";
    for (const auto& t : o.targets) std::cout << " " << name_of(t.target) << "=" << t.value << " (+-" << t.tolerance << ")";
    std::cout << "\n" << header.str() << std::endl;
    header_printed = true;
  };

  std::ofstream csv;
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    csv.open(o.out / "calibration.csv");
    csv << "run";
    for (MicroParameter p : o.parameters) csv << "," << name_of(p);
    csv << ",peak_friction_angle_deg,youngs_modulus_Pa,poisson_ratio,dilation_angle_deg,"
           "residual_friction_angle_deg,wall_time_s,within_tolerance\n";
  }

  // One sample for every run (triaxial_scene.hpp, run_triaxial_on): the
  // search then sees the parameters' effect, not the packing's scatter.
  std::cout << "fdcosim-calibrate: preparing the sample with the case's micro-parameters" << std::endl;
  const PreparedTriaxialSample sample = prepare_triaxial_sample(base);
  std::cout << "fdcosim-calibrate: " << sample.packing.size() << " particles, compacted at micro friction "
            << sample.compaction_friction_deg << " deg, " << sample.wall_time << " s" << std::endl;

  int run_index = 0;
  double last_wall_time = 0.0;
  auto run_test = [&](const std::vector<double>& values) {
    if (!header_printed) print_header();  // the search has accepted its inputs
    TriaxialSettings s = base;
    for (std::size_t k = 0; k < values.size(); ++k) parameter_slot(s.soil, o.parameters[k]) = values[k];
    const TriaxialResult result = run_triaxial_on(sample, s);
    ++run_index;
    last_wall_time = result.wall_time;
    if (!o.out.empty()) write_triaxial_results(result, s, o.out / ("run_" + std::to_string(run_index)));
    return result.properties;
  };
  auto on_run = [&](const CalibrationRun& run) {
    const MacroProperties& m = run.properties;
    char line[512];
    std::string params;
    for (std::size_t k = 0; k < run.parameter_values.size(); ++k)
      params += "  " + format_value(o.parameters[k], run.parameter_values[k]);
    std::snprintf(line, sizeof line, "%3d%s  | %6.2f  %7.2f  %5.3f  %6.2f  %6.2f | %6.1f  %s", run_index,
                  params.c_str(), m.peak_friction_angle_deg, m.youngs_modulus / 1e6, m.poisson_ratio,
                  m.dilation_angle_deg, m.residual_friction_angle_deg, last_wall_time,
                  run.within_tolerance ? "yes" : "no");
    std::cout << line << std::endl;
    if (csv.is_open()) {
      csv << run_index;
      for (double v : run.parameter_values) csv << "," << v;
      csv << "," << m.peak_friction_angle_deg << "," << m.youngs_modulus << "," << m.poisson_ratio << ","
          << m.dilation_angle_deg << "," << m.residual_friction_angle_deg << "," << last_wall_time << ","
          << (run.within_tolerance ? 1 : 0) << std::endl;
    }
  };
  const CalibrationResult result = calibrate(settings, run_test, on_run);

  const CalibrationRun& best = result.runs[result.best_run];
  std::cout << (result.converged ? "landed" : "did not meet every target; closest") << " (run "
            << result.best_run + 1 << " of " << result.runs.size() << "):";
  for (std::size_t k = 0; k < o.parameters.size(); ++k)
    std::cout << " " << name_of(o.parameters[k]) << " = " << format_value(o.parameters[k], best.parameter_values[k]);
  std::cout << "\n  gives";
  for (const auto& t : o.targets) std::cout << " " << name_of(t.target) << " = " << value_of(t.target, best.properties)
                                            << " (target " << t.value << ")";
  std::cout << ", poisson_ratio = " << best.properties.poisson_ratio << ", dilation_angle = "
            << best.properties.dilation_angle_deg << " deg" << std::endl;
  return result.converged ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage;
      return 0;
    }
    if (arg == "--version") {
      std::cout << "fdcosim-calibrate " << FDCOSIM_VERSION << "\n";
      return 0;
    }
  }
  try {
    return calibrate_case(parse(argc, argv));
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-calibrate: " << error.what() << "\n";
    if (argc < 2) std::cerr << usage;
    return 1;
  }
}
