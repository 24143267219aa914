#include "fdcosim/dem/scenes/triaxial_output.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace fdcosim::dem {
namespace {

/// Row-major n × 6 table of a symmetric tensor's components xx yy zz xy xz yz.
std::vector<double> tensor_rows(const std::vector<TriaxialSample>& samples,
                                Eigen::Matrix3d TriaxialSample::*tensor) {
  std::vector<double> rows;
  rows.reserve(6 * samples.size());
  for (const TriaxialSample& x : samples) {
    const Eigen::Matrix3d& s = x.*tensor;
    for (double v : {s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(0, 2), s(1, 2)}) rows.push_back(v);
  }
  return rows;
}

double axis_wall_stress(const TriaxialSample& x, int axis) {
  return 0.5 * (x.wall_stress[2 * axis] + x.wall_stress[2 * axis + 1]);
}

/// Largest of `miss(sample, axis)` over the shear samples after the first
/// 0.1 % of axial strain (the platens' start, as for the lateral stress).
template <class F>
double worst_over_shear(const TriaxialResult& result, F miss) {
  double worst = 0.0;
  for (const TriaxialSample& x : result.shear) {
    if (x.axial_strain <= 1e-3) continue;
    for (int axis = 0; axis < 3; ++axis) worst = std::max(worst, miss(x, axis));
  }
  return worst;
}

template <class F>
std::vector<double> column(const std::vector<TriaxialSample>& samples, F value) {
  std::vector<double> out;
  out.reserve(samples.size());
  for (const TriaxialSample& x : samples) out.push_back(value(x));
  return out;
}

void write_samples(Hdf5File& file, const std::string& group, const std::vector<TriaxialSample>& samples) {
  file.ensure_group(group);
  std::vector<double> walls;
  for (const TriaxialSample& x : samples)
    for (int face = 0; face < 6; ++face) walls.push_back(x.wall_stress[face]);
  file.write(group + "/time", column(samples, [](const TriaxialSample& x) { return x.time; }));
  file.write(group + "/wall_stress", walls, 6);
  file.set_attribute(group + "/wall_stress", "columns", std::string("x_min x_max y_min y_max z_min z_max"));
  file.write(group + "/love_weber_stress", tensor_rows(samples, &TriaxialSample::contact_stress), 6);
  file.set_attribute(group + "/love_weber_stress", "columns", std::string("xx yy zz xy xz yz"));
  file.write(group + "/unbalanced_stress", tensor_rows(samples, &TriaxialSample::unbalanced_stress), 6);
  file.set_attribute(group + "/unbalanced_stress", "columns", std::string("xx yy zz xy xz yz"));
  file.write(group + "/porosity", column(samples, [](const TriaxialSample& x) { return x.porosity; }));
  file.write(group + "/coordination_number",
             column(samples, [](const TriaxialSample& x) { return x.coordination_number; }));
  file.write(group + "/unbalanced_force", column(samples, [](const TriaxialSample& x) { return x.unbalanced_force; }));
}

}  // namespace

double wall_contact_stress_mismatch(const TriaxialResult& result) {
  return worst_over_shear(result, [](const TriaxialSample& x, int axis) {
    return std::abs(x.contact_stress(axis, axis) / axis_wall_stress(x, axis) - 1.0);
  });
}

Eigen::Vector3d wall_contact_stress_offset(const TriaxialResult& result) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const TriaxialSample& x : result.shear) {
    if (x.axial_strain <= 1e-3) continue;
    for (int axis = 0; axis < 3; ++axis) sum[axis] += x.contact_stress(axis, axis) / axis_wall_stress(x, axis) - 1.0;
    ++n;
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : sum;
}

double unbalanced_stress_share(const TriaxialResult& result) {
  return worst_over_shear(result, [](const TriaxialSample& x, int axis) {
    return std::abs(x.unbalanced_stress(axis, axis) / axis_wall_stress(x, axis));
  });
}

double static_wall_contact_stress_mismatch(const TriaxialResult& result) {
  double worst = 0.0;
  for (int axis = 0; axis < 3; ++axis)
    worst = std::max(worst, std::abs(result.rest.contact_stress(axis, axis) / axis_wall_stress(result.rest, axis) - 1.0));
  return worst;
}

double stress_balance_residual(const TriaxialResult& result) {
  return worst_over_shear(result, [](const TriaxialSample& x, int axis) {
    const double wall = axis_wall_stress(x, axis);
    return std::abs((x.contact_stress(axis, axis) - x.unbalanced_stress(axis, axis)) / wall - 1.0);
  });
}

std::string triaxial_summary_json(const TriaxialResult& r, const TriaxialSettings& s) {
  const MacroProperties& p = r.properties;
  // ordered_json: the keys in the order below. A value that is not finite
  // (a property the run could not measure) is written as null.
  nlohmann::ordered_json j;
  auto triple = [](double x, double y, double z) { return nlohmann::ordered_json::array({x, y, z}); };
  j["scene"] = "triaxial";
  j["peak_friction_angle_deg"] = p.peak_friction_angle_deg;
  j["residual_friction_angle_deg"] = p.residual_friction_angle_deg;
  j["youngs_modulus_Pa"] = p.youngs_modulus;
  j["poisson_ratio"] = p.poisson_ratio;
  j["dilation_angle_deg"] = p.dilation_angle_deg;
  j["axial_strain_at_peak"] = p.axial_strain_at_peak;
  j["peak_deviator_stress_Pa"] = p.peak_deviator_stress;
  j["wall_time_s"] = r.wall_time;
  j["n_particles"] = r.n_particles;
  j["d50_m"] = r.d50;
  j["cell_size_m"] = triple(r.initial_cell_size.x(), r.initial_cell_size.y(), r.initial_cell_size.z());
  j["porosity_before_shear"] = r.initial_porosity;
  j["interior_porosity_before_shear"] = r.initial_inner_porosity;
  j["porosity_wall_margin_d50"] = s.porosity_wall_margin;
  j["compaction_friction_deg"] = r.compaction_friction_deg;
  j["compaction_rounds"] = r.compaction_rounds;
  j["confining_stress_Pa"] = s.confining_stress;
  j["axial_strain_rate_per_s"] = s.axial_strain_rate;
  j["final_axial_strain"] = r.shear.empty() ? 0.0 : r.shear.back().axial_strain;
  j["timestep_s"] = r.timestep;
  j["isotropic_stress_error"] = r.isotropic_error;
  j["lateral_stress_error"] = r.lateral_stress_error;
  j["lateral_wall_stress_error"] = r.lateral_wall_error;
  j["wall_vs_contact_stress_error"] = wall_contact_stress_mismatch(r);
  const Eigen::Vector3d offset = wall_contact_stress_offset(r);
  j["wall_vs_contact_stress_mean_offset"] = triple(offset.x(), offset.y(), offset.z());
  j["unbalanced_stress_share"] = unbalanced_stress_share(r);
  j["stress_balance_residual"] = stress_balance_residual(r);
  if (s.rest_after_shear) {
    j["rest_after_shear_reached"] = r.rest_reached;
    j["rest_after_shear_axial_strain"] = r.rest.axial_strain;
    j["rest_after_shear_unbalanced_force"] = r.rest.unbalanced_force;
    j["rest_after_shear_wall_stress_Pa"] =
        triple(axis_wall_stress(r.rest, 0), axis_wall_stress(r.rest, 1), axis_wall_stress(r.rest, 2));
    j["rest_after_shear_love_weber_stress_Pa"] =
        triple(r.rest.contact_stress(0, 0), r.rest.contact_stress(1, 1), r.rest.contact_stress(2, 2));
    j["static_wall_vs_contact_stress_error"] = static_wall_contact_stress_mismatch(r);
  }
  j["micro_parameters"] = {{"particle_modulus_Pa", s.soil.particle_modulus},
                           {"stiffness_ratio", s.soil.stiffness_ratio},
                           {"friction_angle_deg", s.soil.friction_angle_deg},
                           {"rolling_coefficient", s.soil.rolling_coefficient},
                           {"rolling_limit", s.soil.rolling_limit},
                           {"density", s.soil.density}};
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (const TriaxialStageReport& st : r.stages) {
    stages.push_back({{"stage", st.name},
                      {"steps", st.steps},
                      {"porosity", st.porosity},
                      {"mean_wall_stress_Pa", st.mean_stress},
                      {"wall_time_s", st.wall_time}});
  }
  j["stages"] = stages;
  j["table1"] = {{"friction_angle_deg", 45}, {"youngs_modulus_Pa", 40e6}, {"poisson_ratio", 0.3}, {"porosity", 0.41}};
  return j.dump(2) + "\n";
}

void write_triaxial_results(const TriaxialResult& r, const TriaxialSettings& s, const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  {
    // The histories first: they are what the summary is read from.
    Hdf5File file(folder / "triaxial.h5", Hdf5File::Mode::create);
    write_samples(file, "/shear", r.shear);
    const TriaxialCurves& c = r.curves;
    file.write("/shear/axial_strain", c.axial_strain);
    file.write("/shear/volumetric_strain", c.volumetric_strain);
    file.write("/shear/axial_stress", c.axial_stress);
    file.write("/shear/lateral_stress", c.lateral_stress);
    std::vector<double> q(c.axial_stress.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = c.axial_stress[i] - c.lateral_stress[i];
    file.write("/shear/deviator_stress", q);
    file.write("/shear/love_weber_axial_stress",
               column(r.shear, [](const TriaxialSample& x) { return x.contact_stress(2, 2); }));
    file.write("/shear/love_weber_lateral_stress", column(r.shear, [](const TriaxialSample& x) {
                 return 0.5 * (x.contact_stress(0, 0) + x.contact_stress(1, 1));
               }));
    write_samples(file, "/consolidation", r.consolidation);
    file.set_attribute("/", "convention", std::string("compression positive; strains from the start of the shear"));
    file.set_attribute("/", "peak_friction_angle_deg", r.properties.peak_friction_angle_deg);
    file.set_attribute("/", "youngs_modulus_Pa", r.properties.youngs_modulus);
  }
  std::ofstream json(folder / "summary.json");
  json << triaxial_summary_json(r, s);
  if (!json) throw std::runtime_error("triaxial: cannot write " + (folder / "summary.json").string());
}

}  // namespace fdcosim::dem
