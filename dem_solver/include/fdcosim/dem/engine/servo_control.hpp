// The control law of a servo-controlled wall: the wall speed that drives the
// normal stress on the wall towards a target (the surcharge of 5.6 kPa on the
// pull-out box, paper §3.3; the confining stress of a triaxial cell).
//
// Law (the quasi-static Newton step of Tran, Meguid & Chouinard 2013 and
// YADE's TriaxialStressController):
//
//     error   e  = σ_target·A − F_measured            (N, compression > 0)
//     speed   v  = gain · e / (k_wall · dt),   |v| ≤ v_max
//
// where k_wall is the sum of the normal stiffnesses K_N (eq. 3–4) of the
// contacts on the wall at this step. Moving the wall by v·dt = gain·e/k_wall
// would remove the fraction `gain` of the error if the wall's contact springs
// were rigidly backed; the packing behind them is softer (springs in series),
// so the real step removes less: with k_sys ≤ k_wall the error obeys
// e_{n+1} = (1 − gain·k_sys/k_wall)·e_n, which converges monotonically for
// 0 < gain ≤ 1 and never overshoots. The particles' inertia delays the
// response by a wave transit time, which is why gain is kept well below 1
// (default 0.3) and the speed is capped. Without any contact (k_wall = 0, the
// wall still in the air) the wall approaches at v_max.
#pragma once

#include <algorithm>

namespace fdcosim::dem {

struct StressServoSettings {
  double target_stress = 5.6e3;  // Pa, compression positive (paper §3.3)
  double gain = 0.3;             // fraction of the Newton step per timestep, (0, 1]
  double max_speed = 0.1;        // m/s
  /// A rigid plate adds the mean normal speed of the particles it touches to
  /// its correction, as a membrane's nodes do (servo_wall.cpp): under a soil
  /// that flows against it at speed v the correction alone lags by
  /// v k_wall dt / gain. Off for the packing stages, whose settled beds it
  /// would not change but whose cached results it would.
  bool follow_contacts = false;
};

/// Wall speed along its inward normal (positive: into the packing) for the
/// force measured on it, its area, the stiffness of its contacts and dt.
inline double servo_wall_speed(const StressServoSettings& settings, double measured_force,
                               double area, double contact_stiffness, double dt) {
  const double error = settings.target_stress * area - measured_force;
  if (contact_stiffness <= 0.0) return error > 0.0 ? settings.max_speed : -settings.max_speed;
  const double speed = settings.gain * error / (contact_stiffness * dt);
  return std::clamp(speed, -settings.max_speed, settings.max_speed);
}

}  // namespace fdcosim::dem
