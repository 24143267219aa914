#include "fdcosim/dem/scenes/triaxial_output.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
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

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char text[64];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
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
  std::ostringstream j;
  j << "{\n";
  auto field = [&](const char* key, const std::string& value, bool last = false) {
    j << "  \"" << key << "\": " << value << (last ? "\n" : ",\n");
  };
  field("scene", "\"triaxial\"");
  field("peak_friction_angle_deg", number(p.peak_friction_angle_deg));
  field("residual_friction_angle_deg", number(p.residual_friction_angle_deg));
  field("youngs_modulus_Pa", number(p.youngs_modulus));
  field("poisson_ratio", number(p.poisson_ratio));
  field("dilation_angle_deg", number(p.dilation_angle_deg));
  field("axial_strain_at_peak", number(p.axial_strain_at_peak));
  field("peak_deviator_stress_Pa", number(p.peak_deviator_stress));
  field("wall_time_s", number(r.wall_time));
  field("n_particles", std::to_string(r.n_particles));
  field("d50_m", number(r.d50));
  field("cell_size_m", "[" + number(r.initial_cell_size.x()) + ", " + number(r.initial_cell_size.y()) + ", " +
                           number(r.initial_cell_size.z()) + "]");
  field("porosity_before_shear", number(r.initial_porosity));
  field("interior_porosity_before_shear", number(r.initial_inner_porosity));
  field("porosity_wall_margin_d50", number(s.porosity_wall_margin));
  field("compaction_friction_deg", number(r.compaction_friction_deg));
  field("compaction_rounds", std::to_string(r.compaction_rounds));
  field("confining_stress_Pa", number(s.confining_stress));
  field("axial_strain_rate_per_s", number(s.axial_strain_rate));
  field("final_axial_strain", number(r.shear.empty() ? 0.0 : r.shear.back().axial_strain));
  field("timestep_s", number(r.timestep));
  field("isotropic_stress_error", number(r.isotropic_error));
  field("lateral_stress_error", number(r.lateral_stress_error));
  field("lateral_wall_stress_error", number(r.lateral_wall_error));
  field("wall_vs_contact_stress_error", number(wall_contact_stress_mismatch(r)));
  const Eigen::Vector3d offset = wall_contact_stress_offset(r);
  field("wall_vs_contact_stress_mean_offset",
        "[" + number(offset.x()) + ", " + number(offset.y()) + ", " + number(offset.z()) + "]");
  field("unbalanced_stress_share", number(unbalanced_stress_share(r)));
  field("stress_balance_residual", number(stress_balance_residual(r)));
  if (s.rest_after_shear) {
    field("rest_after_shear_reached", r.rest_reached ? "true" : "false");
    field("rest_after_shear_axial_strain", number(r.rest.axial_strain));
    field("rest_after_shear_unbalanced_force", number(r.rest.unbalanced_force));
    field("rest_after_shear_wall_stress_Pa", "[" + number(axis_wall_stress(r.rest, 0)) + ", " +
                                                 number(axis_wall_stress(r.rest, 1)) + ", " +
                                                 number(axis_wall_stress(r.rest, 2)) + "]");
    field("rest_after_shear_love_weber_stress_Pa", "[" + number(r.rest.contact_stress(0, 0)) + ", " +
                                                       number(r.rest.contact_stress(1, 1)) + ", " +
                                                       number(r.rest.contact_stress(2, 2)) + "]");
    field("static_wall_vs_contact_stress_error", number(static_wall_contact_stress_mismatch(r)));
  }
  field("micro_parameters",
        "{\"particle_modulus_Pa\": " + number(s.soil.particle_modulus) + ", \"stiffness_ratio\": " +
            number(s.soil.stiffness_ratio) + ", \"friction_angle_deg\": " + number(s.soil.friction_angle_deg) +
            ", \"rolling_coefficient\": " + number(s.soil.rolling_coefficient) + ", \"rolling_limit\": " +
            number(s.soil.rolling_limit) + ", \"density\": " + number(s.soil.density) + "}");
  std::string stages = "[";
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    const TriaxialStageReport& st = r.stages[i];
    stages += std::string(i ? ", " : "") + "{\"stage\": \"" + st.name + "\", \"steps\": " + std::to_string(st.steps) +
              ", \"porosity\": " + number(st.porosity) + ", \"mean_wall_stress_Pa\": " + number(st.mean_stress) +
              ", \"wall_time_s\": " + number(st.wall_time) + "}";
  }
  field("stages", stages + "]");
  field("table1", "{\"friction_angle_deg\": 45, \"youngs_modulus_Pa\": 40e6, \"poisson_ratio\": 0.3, \"porosity\": 0.41}",
        true);
  j << "}\n";
  return j.str();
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
