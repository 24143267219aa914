// The pull-out numbers the pipe owns, computed from what the FE run
// measured and written at its end to fe.h5 /summary and DIR/fe_summary.json
// (tools/pullout_report.py draws them and merges them into summary.json):
//
//   initial_pressures_Pa       the soil pressure on the pipe before the pull
//                              per zone and location (paper Table 3)
//   peak_pull_force_N, ...     the peak of the pull force, the leading-end
//                              displacement and strain there (Figures 8-10),
//                              and its time
//   peak_force_per_length_N_per_m, asce_eq15_force_per_length_N_per_m,
//   asce_eq15_inputs           the peak per unit length beside the ASCE
//                              1984 axial soil force (eq. 15, Figure 14)
//   front_to_mid_strain        axial strain near the leading end over that
//                              at mid-length, at about 14 mm (Figure 12)
#pragma once

#include <fdcosim/fe/asce_axial_force.hpp>
#include <fdcosim/fe/pipe_model.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fdcosim::fe {

/// A zone of Table 3: the nodes with x_begin <= x <= x_end (m from the
/// trailing end) are averaged.
struct PressureZone {
  const char* name;
  double x_begin, x_end;
};
/// Paper section 3.4 / Table 3: X = 0.5-1, 1.75-2.25 and 3-3.5 m.
inline constexpr std::array<PressureZone, 3> table3_zones{
    {{"zone1", 0.5, 1.0}, {"zone2", 1.75, 2.25}, {"zone3", 3.0, 3.5}}};

/// A location of Table 3, by its angle from the crown (Figure 7a); both
/// sides count for the springline and the haunches.
struct PressureLocation {
  const char* name;
  double angle_from_crown_degrees;
};
inline constexpr std::array<PressureLocation, 5> table3_locations{{{"crown", 0.0},
                                                                   {"upper_haunch", 45.0},
                                                                   {"springline", 90.0},
                                                                   {"lower_haunch", 135.0},
                                                                   {"invert", 180.0}}};
/// A node belongs to a location when its angle from the crown is within
/// this of the location's: one lattice line per side on meshes of up to 36
/// lines around (the cases have 8 to 32).
inline constexpr double location_angle_tolerance_degrees = 5.0;

/// The inward soil pressure (Pa) per zone (outer, table3_zones order) and
/// location (inner, table3_locations order): at each interface node the
/// inward radial component of its nodal force over the node's tributary
/// area (a quarter of each outer quad around it), averaged over the nodes
/// of the location in the zone; NaN when no node is there (a short pipe).
/// `interface_forces` holds 3 values per interface node (model.interface).
std::vector<std::vector<double>> initial_pressures(const PipeModel& model, const std::vector<double>& interface_forces);

/// The front/mid strain ratio of Figure 12 along one line of the outer
/// surface: the segment strains interpolated linearly to the nodes (the end
/// nodes take their segment's), then read at `front_distance` from the
/// leading end and at mid-length.
struct FrontMidStrain {
  double front_strain = 0.0, mid_strain = 0.0;
  double ratio = 0.0;  // NaN when the mid strain is zero
};
FrontMidStrain front_mid_strain(const std::vector<double>& node_x, const std::vector<double>& segment_x,
                                const std::vector<double>& segment_strain, double front_distance);

/// Collects the run's numbers as it goes (RunRecorder feeds it) and gives
/// them as JSON at the end.
class PullOutSummary {
 public:
  /// The profile whose leading-end displacement is nearest this gives the
  /// front/mid strain ratio: Figure 12's 14 mm.
  static constexpr double strain_ratio_displacement = 0.014;  // m
  /// "Front" in Figure 12: 0.1 m from the leading end.
  static constexpr double front_strain_distance = 0.1;  // m

  PullOutSummary(const PipeModel& model, const AsceInputs& asce);

  /// One time-series sample (the peak is the first sample of largest force).
  void observe_sample(double time, double leading_end_displacement, double pull_force, double gauge_strain);
  /// A profile snapshot written as fe.h5 /profiles/`profile` at displacement u.
  void observe_profile(const std::string& profile, double leading_end_displacement, const std::vector<double>& u);
  /// The soil's interface nodal forces before the pull (coupled runs).
  void set_initial_interface_forces(const std::vector<double>& forces);

  nlohmann::ordered_json to_json() const;

  /// The profile the front/mid strain ratio is taken from.
  struct StrainProfile {
    std::string profile;
    double leading_end_displacement;
    FrontMidStrain strain;
  };
  /// What the run has observed so far (a checkpoint keeps it).
  struct State {
    std::uint64_t n_samples = 0;
    double peak_time = 0.0, peak_force = 0.0, peak_displacement = 0.0, peak_strain = 0.0;
    double final_displacement = 0.0;
    std::vector<double> initial_forces;
    std::optional<StrainProfile> strain_profile;
  };
  State state() const;
  void restore(const State& state);

 private:
  const PipeModel& model_;
  AsceInputs asce_;
  std::size_t n_samples_ = 0;
  double peak_time_ = 0.0, peak_force_ = 0.0, peak_displacement_ = 0.0, peak_strain_ = 0.0;
  double final_displacement_ = 0.0;
  std::vector<double> initial_forces_;
  std::optional<StrainProfile> strain_profile_;
};

}  // namespace fdcosim::fe
