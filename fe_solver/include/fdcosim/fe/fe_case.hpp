// Everything the FE process reads from the [fe] section of a case, with its
// default, range and meaning declared once (in src/fe_case.cpp). Only this
// reader and the material registry touch the case file.
//
// [fe]                       degree, incompatible_modes, density, mass_scaling, finite_strain
// [fe.pipe]                  geometry and mesh (paper section 3.1)
// [fe.material]              law = "linear_elastic" | "kondner" and its parameters
// [fe.damping]               ratio (paper Table 2: 0.2), reference_frequency, local
// [fe.timestep]              safety, basis, recompute_every
// [fe.supports]              leading_end, trailing_end, pulled_components
// [fe.pull]                  speed, target_displacement, start_time
// [fe.loads]                 axial_shear, end_force, self_weight, gravity, ramp_time
// [fe.run]                   duration, relaxed_tolerance (standalone runs)
// [fe.output]                gauge_distance, profiles_at, series_interval
// [fe.asce]                  unit_weight, burial_depth, soil_friction_angle, interface_factor (eq. 15)
#pragma once

#include <fdcosim/fe/asce_axial_force.hpp>
#include <fdcosim/fe/internal_force.hpp>
#include <fdcosim/fe/material.hpp>
#include <fdcosim/fe/pipe_model.hpp>

#include <array>
#include <memory>
#include <vector>

namespace fdcosim::casefile {
class Section;
}

namespace fdcosim::fe {

/// How an end face is held. `pulled` moves the face by the [fe.pull] history.
enum class EndSupport { free, axial, fixed, pulled };

struct PullSettings {
  double speed = 0.01;                 // m/s, axial velocity of the leading-end face
  double target_displacement = 0.015;  // m, held there afterwards
  double start_time = 0.0;             // s
  bool all_components = false;         // false: only u_x prescribed (the face may ovalise)
  /// Prescribed leading-end displacement at time t.
  double displacement(double t) const;
  double end_time() const { return start_time + target_displacement / speed; }
};

struct LoadSettings {
  double axial_shear = 0.0;  // Pa, uniform traction in +x on the outer surface
  double end_force = 0.0;    // N, axial force spread over the leading-end face
  bool self_weight = false;
  std::array<double, 3> gravity{0.0, 0.0, -9.81};
  double ramp_time = 0.0;  // s, loads grow linearly from 0 over this time
  double factor(double t) const { return ramp_time > 0.0 && t < ramp_time ? t / ramp_time : 1.0; }
};

struct DampingSettings {
  double ratio = 0.2;                // paper Table 2
  double reference_frequency = 0.0;  // rad/s; 0: first axial mode of the pipe held at one end
  double local = 0.0;                // Cundall's local damping coefficient (YADE's 0.2 on the grains)
};

// What the stable step is taken from. `bound`: eq. (10)-(11) with
// Gershgorin's bound on the largest eigenvalue of M^-1 K, never above the
// true critical step (within 1.6x of it in dt on the paper mesh). `eigenvalue`:
// the critical step itself, 2 / sqrt(lambda_max) by Lanczos on the current
// tangent: no margin is left, so the safety factor carries all of it.
enum class StepBasis { bound, eigenvalue };

struct TimeStepSettings {
  double safety = 0.9;                // dt = safety * the stable step on `basis`
  StepBasis basis = StepBasis::bound;
  std::size_t recompute_every = 0;    // steps; 0: never for linear small strain, 2000 otherwise
};

struct RunSettings {
  double duration = 0.0;             // s; 0: automatic (see fe_case.cpp)
  double relaxed_tolerance = 1e-4;   // stop when |P - f_int| < tol * (|P| + |reaction|)
};

struct OutputSettings {
  double gauge_distance = 0.1;       // m from the leading end, outer surface
  std::vector<double> profiles_at;   // leading-end displacements, m
  double series_interval = 0.0;      // s; 0: about 2000 samples per run
};

struct FeSettings {
  PipeGeometry pipe;
  double density = 940.0;
  // Mass scaling for quasi-static runs: the inertia of eq. (9) is that of
  // density * mass_scaling, the weight that of density. The stable step of
  // eq. (10) grows by sqrt(mass_scaling); the kinetic-to-internal energy
  // ratio (results, report) says whether the run stayed quasi-static.
  double mass_scaling = 1.0;
  double inertial_density() const { return density * mass_scaling; }
  Kinematics kinematics = Kinematics::small_strain;
  std::unique_ptr<Material> material;
  DampingSettings damping;
  TimeStepSettings timestep;
  EndSupport leading_end = EndSupport::pulled;
  EndSupport trailing_end = EndSupport::free;
  PullSettings pull;
  LoadSettings loads;
  RunSettings run;
  OutputSettings output;
  AsceInputs asce;  // eq. 15 beside the peak in fe_summary.json
};

/// Reads and validates [fe]; every subsection is finished (unknown keys fail).
FeSettings read_fe_settings(const casefile::Section& fe_section);

/// The damping coefficient c of eq. (9), 1/s: c = 2 ratio omega_ref, so the
/// reference mode is damped at `ratio` of critical (mass-proportional damping
/// damps mode i at ratio c / (2 omega_i)). omega_ref defaults to the first
/// axial mode of the pipe held at one end, pi / (2 L) sqrt(E / rho).
double damping_coefficient(const FeSettings& settings);

const char* to_string(EndSupport support);
const char* to_string(StepBasis basis);

}  // namespace fdcosim::fe
