#include <fdcosim/fe/pipe_monitors.hpp>
#include <fdcosim/fe/pullout_summary.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fdcosim::fe {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// Linear interpolation in ascending `xs`, held constant beyond the ends.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty() || xs.size() != ys.size())
    throw std::invalid_argument("interpolate: " + std::to_string(xs.size()) + " abscissae for " +
                                std::to_string(ys.size()) + " values (expected as many, at least one)");
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const std::size_t k = std::size_t(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  const double w = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
  return ys[k - 1] + w * (ys[k] - ys[k - 1]);
}

}  // namespace

std::vector<std::vector<double>> initial_pressures(const PipeModel& model, const std::vector<double>& interface_forces) {
  const std::vector<std::uint32_t>& nodes = model.interface.nodes;
  const std::size_t n = nodes.size();
  if (interface_forces.size() != 3 * n)
    throw std::invalid_argument("initial_pressures: " + std::to_string(interface_forces.size()) +
                                " force values for " + std::to_string(n) + " interface nodes (expected 3 per node)");
  const auto coordinate = [&](std::size_t m, unsigned c) { return model.reference_positions[3 * nodes[m] + c]; };
  // The axis: the middle of the interface's extent in y and z.
  double y_min = INFINITY, y_max = -INFINITY, z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t m = 0; m < n; ++m) {
    y_min = std::min(y_min, coordinate(m, 1));
    y_max = std::max(y_max, coordinate(m, 1));
    z_min = std::min(z_min, coordinate(m, 2));
    z_max = std::max(z_max, coordinate(m, 2));
  }
  const double axis_y = 0.5 * (y_max + y_min), axis_z = 0.5 * (z_max + z_min);
  // Tributary area: a quarter of each quad (half the norm of the cross
  // product of its diagonals) to each of its corners.
  std::vector<double> area(n, 0.0);
  for (const auto& quad : model.interface.quads) {
    double d1[3], d2[3];
    for (unsigned c = 0; c < 3; ++c) {
      d1[c] = coordinate(quad[2], c) - coordinate(quad[0], c);
      d2[c] = coordinate(quad[3], c) - coordinate(quad[1], c);
    }
    const double cross[3] = {d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                             d1[0] * d2[1] - d1[1] * d2[0]};
    const double quad_area = 0.5 * std::sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
    for (const std::uint32_t corner : quad) area[corner] += quad_area / 4.0;
  }
  std::vector<double> pressure(n), angle_from_crown(n);
  for (std::size_t m = 0; m < n; ++m) {
    const double dy = coordinate(m, 1) - axis_y, dz = coordinate(m, 2) - axis_z;
    const double radius = std::hypot(dy, dz);
    const double inward_force = -(interface_forces[3 * m + 1] * dy + interface_forces[3 * m + 2] * dz) / radius;
    pressure[m] = inward_force / std::max(area[m], 1e-30);
    angle_from_crown[m] = std::acos(std::clamp(dz / radius, -1.0, 1.0)) * 180.0 / pi;
  }
  std::vector<std::vector<double>> out;
  for (const PressureZone& zone : table3_zones) {
    std::vector<double>& row = out.emplace_back();
    for (const PressureLocation& location : table3_locations) {
      double sum = 0.0;
      std::size_t count = 0;
      for (std::size_t m = 0; m < n; ++m) {
        const double x = coordinate(m, 0);
        if (x >= zone.x_begin && x <= zone.x_end &&
            std::abs(angle_from_crown[m] - location.angle_from_crown_degrees) < location_angle_tolerance_degrees) {
          sum += pressure[m];
          ++count;
        }
      }
      row.push_back(count ? sum / double(count) : not_a_number);
    }
  }
  return out;
}

FrontMidStrain front_mid_strain(const std::vector<double>& node_x, const std::vector<double>& segment_x,
                                const std::vector<double>& segment_strain, double front_distance) {
  if (node_x.size() < 2 || !std::is_sorted(node_x.begin(), node_x.end()))
    throw std::invalid_argument("front_mid_strain: the line has " + std::to_string(node_x.size()) +
                                " nodes (expected at least 2, in ascending x)");
  std::vector<double> node_strain;
  node_strain.reserve(node_x.size());
  for (const double x : node_x) node_strain.push_back(interpolate(segment_x, segment_strain, x));
  FrontMidStrain out;
  out.front_strain = interpolate(node_x, node_strain, node_x.back() - front_distance);
  out.mid_strain = interpolate(node_x, node_strain, 0.5 * (node_x.front() + node_x.back()));
  out.ratio = out.mid_strain != 0.0 ? out.front_strain / out.mid_strain : not_a_number;
  return out;
}

PullOutSummary::PullOutSummary(const PipeModel& model, const AsceInputs& asce) : model_(model), asce_(asce) {}

void PullOutSummary::observe_sample(double time, double leading_end_displacement, double pull_force,
                                    double gauge_strain) {
  if (n_samples_ == 0 || pull_force > peak_force_) {
    peak_time_ = time;
    peak_force_ = pull_force;
    peak_displacement_ = leading_end_displacement;
    peak_strain_ = gauge_strain;
  }
  final_displacement_ = leading_end_displacement;
  ++n_samples_;
}

void PullOutSummary::observe_profile(const std::string& profile, double leading_end_displacement,
                                     const std::vector<double>& u) {
  // The first of the profiles nearest the displacement is kept.
  if (strain_profile_ && std::abs(strain_profile_->leading_end_displacement - strain_ratio_displacement) <=
                             std::abs(leading_end_displacement - strain_ratio_displacement))
    return;
  for (const LineProfile& line : line_profiles(model_, u))
    if (line.name == "crown")
      strain_profile_ = StrainProfile{profile, leading_end_displacement,
                                      front_mid_strain(line.x, line.x_mid, line.axial_strain, front_strain_distance)};
}

void PullOutSummary::set_initial_interface_forces(const std::vector<double>& forces) { initial_forces_ = forces; }

PullOutSummary::State PullOutSummary::state() const {
  return {n_samples_,          peak_time_,      peak_force_,    peak_displacement_, peak_strain_,
          final_displacement_, initial_forces_, strain_profile_};
}

void PullOutSummary::restore(const State& state) {
  n_samples_ = std::size_t(state.n_samples);
  peak_time_ = state.peak_time;
  peak_force_ = state.peak_force;
  peak_displacement_ = state.peak_displacement;
  peak_strain_ = state.peak_strain;
  final_displacement_ = state.final_displacement;
  initial_forces_ = state.initial_forces;
  strain_profile_ = state.strain_profile;
}

nlohmann::ordered_json PullOutSummary::to_json() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  if (n_samples_ > 0) {
    const double length = model_.geometry.length;
    const AsceAxialForce asce = asce_axial_force_per_length(asce_, model_.geometry.outside_diameter);
    out["peak_pull_force_N"] = peak_force_;
    out["leading_end_displacement_at_peak_m"] = peak_displacement_;
    out["leading_end_strain_at_peak"] = peak_strain_;
    out["time_at_peak_s"] = peak_time_;
    out["peak_force_per_length_N_per_m"] = peak_force_ / length;
    out["asce_eq15_force_per_length_N_per_m"] = asce.force_per_length;
    out["asce_eq15_inputs"] = {{"unit_weight_N_per_m3", asce_.unit_weight},
                               {"H_m", asce_.burial_depth},
                               {"D_m", model_.geometry.outside_diameter},
                               {"K0", asce.k0},
                               {"delta_deg", asce.delta_degrees},
                               {"interface_factor_f", asce_.interface_factor}};
    out["final_leading_end_displacement_m"] = final_displacement_;
  }
  if (!initial_forces_.empty()) {
    const std::vector<std::vector<double>> pressures = initial_pressures(model_, initial_forces_);
    nlohmann::ordered_json& table = out["initial_pressures_Pa"];
    for (std::size_t z = 0; z < table3_zones.size(); ++z)
      for (std::size_t l = 0; l < table3_locations.size(); ++l)
        table[table3_zones[z].name][table3_locations[l].name] = pressures[z][l];  // NaN is written as null
  }
  if (strain_profile_) {
    const FrontMidStrain& s = strain_profile_->strain;
    out["front_to_mid_strain"] = {{"at_leading_displacement_m", strain_profile_->leading_end_displacement},
                                  {"front_strain", s.front_strain},
                                  {"mid_strain", s.mid_strain},
                                  {"ratio", s.ratio},
                                  {"profile", strain_profile_->profile}};
  }
  return out;
}

}  // namespace fdcosim::fe
