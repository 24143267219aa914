#include "fdcosim/dem/scenes/soil_stress_summary.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace fdcosim::dem {

double interface_radius(const std::vector<double>& vertex_coordinates) {
  if (vertex_coordinates.empty() || vertex_coordinates.size() % 3 != 0)
    throw std::invalid_argument("interface_radius: " + std::to_string(vertex_coordinates.size()) +
                                " coordinates (expected 3 per vertex, at least one vertex)");
  double y_min = INFINITY, y_max = -INFINITY, z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t k = 0; k < vertex_coordinates.size(); k += 3) {
    y_min = std::min(y_min, vertex_coordinates[k + 1]);
    y_max = std::max(y_max, vertex_coordinates[k + 1]);
    z_min = std::min(z_min, vertex_coordinates[k + 2]);
    z_max = std::max(z_max, vertex_coordinates[k + 2]);
  }
  const double axis_y = 0.5 * (y_min + y_max), axis_z = 0.5 * (z_min + z_max);
  double radius = 0.0;
  for (std::size_t k = 0; k < vertex_coordinates.size(); k += 3)
    radius = std::max(radius, std::hypot(vertex_coordinates[k + 1] - axis_y, vertex_coordinates[k + 2] - axis_z));
  return radius;
}

SoilStressSummary::SoilStressSummary(double pipe_radius) : pipe_radius_(pipe_radius) {}

void SoilStressSummary::observe(const Simulation& simulation, const std::string& reason,
                                double leading_end_displacement) {
  const bool pull_start = !before_pull_ && reason.find("pull_start") != std::string::npos;
  const bool nearer = !pulled_ || std::abs(leading_end_displacement - pulled_displacement) <
                                      std::abs(pulled_->leading_end_displacement - pulled_displacement);
  if (!pull_start && !nearer) return;
  const Moment moment{reason, leading_end_displacement, soil_contact_state(simulation)};
  if (pull_start) before_pull_ = moment;
  if (nearer) pulled_ = moment;
}

void SoilStressSummary::write(const std::filesystem::path& json_path, const std::filesystem::path& h5_path) const {
  if (!pulled_) return;
  // Both moments in the slabs of the pulled one's box, as the figure draws them.
  const Vec3& lower = pulled_->state.lower;
  const Vec3& upper = pulled_->state.upper;
  const auto slabs = [&](const Moment& m) { return slab_stresses(m.state.contacts, lower, upper, pipe_radius_, n_slabs); };
  const auto as_json = [](const SlabStresses& s) {
    return nlohmann::ordered_json{{"x_centre", s.x_centre}, {"xx", s.xx}, {"yy", s.yy}, {"zz", s.zz}};
  };
  const double box_section = (upper.y() - lower.y()) * (upper.z() - lower.z());
  const SlabStresses pulled = slabs(*pulled_);
  nlohmann::ordered_json stress{{"pulled", as_json(pulled)}};
  std::optional<SlabStresses> before;
  if (before_pull_) {
    before = slabs(*before_pull_);
    stress["before_pull"] = as_json(*before);
  }
  stress["pulled_leading_end_displacement_m"] = pulled_->leading_end_displacement;
  stress["pulled_reason"] = pulled_->reason;
  stress["box_section_m2"] = box_section;
  stress["pipe_radius_m"] = pipe_radius_;
  {
    std::ofstream out(json_path);
    out << nlohmann::ordered_json{{"stress_along_box", stress}}.dump(2) << "\n";
    if (!out) throw std::runtime_error(json_path.string() + ": write failed");
  }
  Hdf5File file(h5_path, Hdf5File::Mode::append);
  const std::string group = "/summary/stress_along_box";
  file.ensure_group(group);
  const auto write_slabs = [&](const std::string& name, const SlabStresses& s) {
    file.ensure_group(group + "/" + name);
    file.write(group + "/" + name + "/x_centre", s.x_centre);
    file.write(group + "/" + name + "/xx", s.xx);
    file.write(group + "/" + name + "/yy", s.yy);
    file.write(group + "/" + name + "/zz", s.zz);
  };
  write_slabs("pulled", pulled);
  if (before) write_slabs("before_pull", *before);
  file.set_attribute(group, "pulled_leading_end_displacement_m", pulled_->leading_end_displacement);
  file.set_attribute(group, "pulled_reason", pulled_->reason);
  file.set_attribute(group, "box_section_m2", box_section);
  file.set_attribute(group, "pipe_radius_m", pipe_radius_);
}

}  // namespace fdcosim::dem
