// The pull-out numbers the FE computes at the end of a run
// (pullout_summary.hpp): Table 3's initial pressures from interface nodal
// forces, eq. 15, the front/mid strain ratio of Figure 12 and the peak.
// Each against a closed form for a hand-made load or displacement field;
// the tolerances are round-off of the few operations involved (1e-12
// relative), except where a paper's rounded number is the reference.
#include <fdcosim/fe/pullout_summary.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace fdcosim::fe {
namespace {

constexpr double pi = 3.14159265358979323846;

PipeGeometry paper_pipe() { return PipeGeometry{}; }  // 3.85 m, 16 around x 77 along (section 3.1)

double node_x(const PipeModel& model, std::size_t m) {
  return model.reference_positions[3 * model.interface.nodes[m]];
}
double node_angle(const PipeModel& model, std::size_t m) {  // theta of pipe_model.hpp, from +y towards +z
  const std::uint32_t n = model.interface.nodes[m];
  return std::atan2(model.reference_positions[3 * n + 2], model.reference_positions[3 * n + 1]);
}

// Nodal forces of a radial pressure p(theta, x) pushing inward on the
// polygonal tube: p at the node times its share of the outer surface (the
// chord 2 R sin(pi / N) times the spacing h along, halved at the pipe's ends).
template <class Pressure>
std::vector<double> radial_pressure_forces(const PipeModel& model, Pressure pressure) {
  const PipeGeometry& g = model.geometry;
  const double chord = g.outside_diameter * std::sin(pi / g.elements_around);
  const double spacing = g.length / g.elements_along;
  std::vector<double> forces;
  for (std::size_t m = 0; m < model.interface.nodes.size(); ++m) {
    const double x = node_x(model, m), theta = node_angle(model, m);
    const bool at_end = x < 1e-9 || x > g.length - 1e-9;
    const double f = pressure(theta, x) * chord * spacing * (at_end ? 0.5 : 1.0);
    forces.insert(forces.end(), {0.0, -f * std::cos(theta), -f * std::sin(theta)});
  }
  return forces;
}

TEST(InitialPressures, UniformPressureOnTheFacesReadsItsRadialPartAtEveryZoneAndLocation) {
  // p on every flat quad, its resultant p A n_quad shared by its corners:
  // at a node the face normals are pi / N off the radius, so the inward
  // force over the tributary area is p cos(pi / N), everywhere.
  const PipeModel model = build_pipe_model(paper_pipe(), 940.0);
  const double p = 5.24e3;
  std::vector<double> forces(3 * model.interface.nodes.size(), 0.0);
  for (const auto& quad : model.interface.quads) {
    double centre_y = 0.0, centre_z = 0.0;
    for (const std::uint32_t corner : quad) {
      centre_y += 0.25 * model.reference_positions[3 * model.interface.nodes[corner] + 1];
      centre_z += 0.25 * model.reference_positions[3 * model.interface.nodes[corner] + 2];
    }
    const double radius = std::hypot(centre_y, centre_z);
    const double chord = model.geometry.outside_diameter * std::sin(pi / model.geometry.elements_around);
    const double area = chord * model.geometry.length / model.geometry.elements_along;
    for (const std::uint32_t corner : quad) {
      forces[3 * corner + 1] -= 0.25 * p * area * centre_y / radius;
      forces[3 * corner + 2] -= 0.25 * p * area * centre_z / radius;
    }
  }
  const auto pressures = initial_pressures(model, forces);
  const double expected = p * std::cos(pi / model.geometry.elements_around);
  ASSERT_EQ(pressures.size(), table3_zones.size());
  for (const auto& zone : pressures) {
    ASSERT_EQ(zone.size(), table3_locations.size());
    for (const double value : zone) EXPECT_NEAR(value / expected, 1.0, 1e-12);
  }
}

TEST(InitialPressures, EachLocationAndZoneReadsItsOwnPressure) {
  // A Hoeg-like distribution, vertical p_v at crown and invert, lateral p_h
  // at the springlines (p_v cos^2 + p_h sin^2 of the angle from the crown),
  // growing along the pipe as 1 + x / m: the zone's value is the mean of
  // (1 + x) over its nodes, x = 0.5, 0.55, ..., 1.0 in zone 1 (mean 0.75),
  // and so on, times the location's p.
  const PipeModel model = build_pipe_model(paper_pipe(), 940.0);
  const double p_v = 5.24e3, p_h = 10.16e3;
  const auto at_angle_from_crown = [&](double degrees) {
    const double a = degrees * pi / 180.0;
    return p_v * std::cos(a) * std::cos(a) + p_h * std::sin(a) * std::sin(a);
  };
  const auto pressure = [&](double theta, double x) {
    const double from_crown = pi / 2.0 - theta;  // crown at theta = 90 deg
    return (p_v * std::cos(from_crown) * std::cos(from_crown) + p_h * std::sin(from_crown) * std::sin(from_crown)) *
           (1.0 + x);
  };
  const auto pressures = initial_pressures(model, radial_pressure_forces(model, pressure));
  const double mean_x[] = {0.75, 2.0, 3.25};
  for (std::size_t z = 0; z < table3_zones.size(); ++z)
    for (std::size_t l = 0; l < table3_locations.size(); ++l)
      EXPECT_NEAR(pressures[z][l] / (at_angle_from_crown(table3_locations[l].angle_from_crown_degrees) *
                                     (1.0 + mean_x[z])),
                  1.0, 1e-12)
          << table3_zones[z].name << " " << table3_locations[l].name;
}

TEST(InitialPressures, ZonesBeyondAShortPipeAreNotANumber) {
  // The end-to-end case's 0.6 m pipe reaches only zone 1 (x = 0.5-1 m).
  PipeGeometry g = paper_pipe();
  g.length = 0.6;
  g.elements_along = 12;
  const PipeModel model = build_pipe_model(g, 940.0);
  const auto pressures = initial_pressures(model, radial_pressure_forces(model, [](double, double) { return 7.7e3; }));
  for (const double value : pressures[0]) EXPECT_NEAR(value / 7.7e3, 1.0, 1e-12);
  for (std::size_t z = 1; z < table3_zones.size(); ++z)
    for (const double value : pressures[z]) EXPECT_TRUE(std::isnan(value));
}

TEST(InitialPressures, RefusesForcesOfAnotherInterface) {
  const PipeModel model = build_pipe_model(paper_pipe(), 940.0);
  EXPECT_THROW(initial_pressures(model, std::vector<double>(3)), std::invalid_argument);
}

TEST(AsceAxialForce, PaperInputsGiveThePapersValue) {
  // Table 1's soil and the ASCE f = 0.6: the paper's 1.13 kN/m (Figure 14),
  // given to three digits, so within half a unit of the last (0.5 %).
  const AsceAxialForce f = asce_axial_force_per_length(AsceInputs{}, 0.1143);
  EXPECT_NEAR(f.force_per_length / 1.13e3, 1.0, 0.005);
  EXPECT_NEAR(f.k0, 1.0 - std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(f.delta_degrees, 27.0, 1e-12);
}

TEST(AsceAxialForce, ClosedFormAtThirtyDegrees) {
  // phi = 30 deg, f = 1: K0 = 1/2, tan(delta) = 1/sqrt(3), so
  // F / L = gamma H pi D (3/4) / sqrt(3).
  AsceInputs inputs;
  inputs.unit_weight = 18e3;
  inputs.burial_depth = 1.2;
  inputs.soil_friction_angle = 30.0;
  inputs.interface_factor = 1.0;
  const AsceAxialForce f = asce_axial_force_per_length(inputs, 0.2);
  EXPECT_NEAR(f.force_per_length / (18e3 * 1.2 * pi * 0.2 * 0.75 / std::sqrt(3.0)), 1.0, 1e-12);
  inputs.interface_factor = 0.0;  // a frictionless interface takes no axial load
  EXPECT_EQ(asce_axial_force_per_length(inputs, 0.2).force_per_length, 0.0);
}

TEST(FrontMidStrain, LinearStrainFieldGivesItsRatio) {
  // u = a x + b x^2 / 2: the segment strains are exactly a + b x_mid, their
  // interpolation to the interior nodes is exact, and the front (L - 0.1,
  // a node) and the middle (L / 2, between nodes) read a + b x.
  const double a = 1e-3, b = 5e-4, length = 3.85, h = 0.05;
  std::vector<double> x, x_mid, strain;
  for (int i = 0; i <= 77; ++i) x.push_back(i * h);
  for (int i = 0; i < 77; ++i) {
    x_mid.push_back(0.5 * (x[i] + x[i + 1]));
    const double u0 = a * x[i] + 0.5 * b * x[i] * x[i], u1 = a * x[i + 1] + 0.5 * b * x[i + 1] * x[i + 1];
    strain.push_back((u1 - u0) / (x[i + 1] - x[i]));
  }
  const FrontMidStrain s = front_mid_strain(x, x_mid, strain, 0.1);
  EXPECT_NEAR(s.front_strain / (a + b * (length - 0.1)), 1.0, 1e-12);
  EXPECT_NEAR(s.mid_strain / (a + b * 0.5 * length), 1.0, 1e-12);
  EXPECT_NEAR(s.ratio / ((a + b * (length - 0.1)) / (a + b * 0.5 * length)), 1.0, 1e-12);
}

TEST(FrontMidStrain, NoMidStrainGivesNoRatio) {
  const std::vector<double> x{0.0, 1.0, 2.0}, x_mid{0.5, 1.5}, strain{0.0, 0.0};
  EXPECT_TRUE(std::isnan(front_mid_strain(x, x_mid, strain, 0.1).ratio));
  EXPECT_THROW(front_mid_strain({2.0, 1.0}, {1.5}, {0.0}, 0.1), std::invalid_argument);
}

TEST(PullOutSummary, PeakPerLengthAndTheProfileNearestFourteenMillimetres) {
  const PipeModel model = build_pipe_model(paper_pipe(), 940.0);
  PullOutSummary summary(model, AsceInputs{});
  // Samples: the peak is the first of the largest force.
  summary.observe_sample(0.0, 0.000, 0.0, 0.0);
  summary.observe_sample(1.2, 0.012, 6.4e3, 3.7e-3);
  summary.observe_sample(1.3, 0.013, 6.4e3, 3.8e-3);
  summary.observe_sample(1.5, 0.015, 6.1e3, 3.5e-3);
  // Profiles of u_x = c (a x + b x^2 / 2) at 10 and 14.2 mm of pull (c
  // differs so the chosen one shows); the 14.2 mm one is nearest 14 mm.
  const double a = 1e-3, b = 5e-4;
  const auto field = [&](double c) {
    std::vector<double> u(3 * model.n_nodes, 0.0);
    for (std::size_t n = 0; n < model.n_nodes; ++n) {
      const double x = model.reference_positions[3 * n];
      u[3 * n] = c * (a * x + 0.5 * b * x * x);
    }
    return u;
  };
  summary.observe_profile("0000", 0.010, field(1.0));
  summary.observe_profile("0001", 0.0142, field(2.0));
  summary.observe_profile("0002", 0.0158, field(3.0));  // farther: not taken
  const nlohmann::ordered_json json = summary.to_json();
  EXPECT_EQ(json["peak_pull_force_N"].get<double>(), 6.4e3);
  EXPECT_EQ(json["leading_end_displacement_at_peak_m"].get<double>(), 0.012);
  EXPECT_EQ(json["leading_end_strain_at_peak"].get<double>(), 3.7e-3);
  EXPECT_EQ(json["time_at_peak_s"].get<double>(), 1.2);
  EXPECT_NEAR(json["peak_force_per_length_N_per_m"].get<double>(), 6.4e3 / 3.85, 1e-9);
  EXPECT_EQ(json["final_leading_end_displacement_m"].get<double>(), 0.015);
  EXPECT_EQ(json["asce_eq15_inputs"]["D_m"].get<double>(), 0.1143);
  const auto& ratio = json["front_to_mid_strain"];
  EXPECT_EQ(ratio["profile"].get<std::string>(), "0001");
  EXPECT_EQ(ratio["at_leading_displacement_m"].get<double>(), 0.0142);
  EXPECT_NEAR(ratio["front_strain"].get<double>() / (2.0 * (a + b * 3.75)), 1.0, 1e-12);
  EXPECT_NEAR(ratio["ratio"].get<double>() / ((a + b * 3.75) / (a + b * 1.925)), 1.0, 1e-12);
  EXPECT_FALSE(json.contains("initial_pressures_Pa"));  // no coupled hold: no forces
}

}  // namespace
}  // namespace fdcosim::fe
