#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/fe_case.hpp>

#include <algorithm>
#include <cmath>

namespace fdcosim::fe {
namespace {

using casefile::Section;

EndSupport parse_support(const std::string& name) {
  if (name == "free") return EndSupport::free;
  if (name == "axial") return EndSupport::axial;
  if (name == "fixed") return EndSupport::fixed;
  return EndSupport::pulled;
}

PipeGeometry read_pipe(const Section& s, unsigned degree) {
  PipeGeometry g;
  g.outside_diameter = s.number("outside_diameter", 0.1143, casefile::positive(),
                                "outside diameter of the pipe, m (paper section 3.1)");
  g.wall_thickness = s.number("wall_thickness", 0.0103, casefile::positive(), "wall thickness, m");
  g.length = s.number("length", 3.85, casefile::positive(), "pipe length along x, m");
  g.elements_around = unsigned(s.integer("elements_around", 16, 3, 4096, "elements around the circumference"));
  g.elements_along = unsigned(s.integer("elements_along", 77, 1, 100000, "elements along the pipe"));
  g.elements_through = unsigned(s.integer("elements_through", 1, 1, 64, "elements through the wall"));
  g.degree = degree;
  const auto axis = s.numbers("axis_position", {0.0, 0.0}, 2,
                              "y, z of the pipe axis in the coupled scene's frame (the DEM box), m");
  g.axis_y = axis[0];
  g.axis_z = axis[1];
  if (!(2.0 * g.wall_thickness < g.outside_diameter))
    s.fail("wall_thickness", "must be less than half the outside diameter");
  s.finish();
  return g;
}

}  // namespace

double PullSettings::displacement(double t) const {
  if (t <= start_time) return 0.0;
  return std::min(speed * (t - start_time), target_displacement);
}

const char* to_string(EndSupport support) {
  switch (support) {
    case EndSupport::free: return "free";
    case EndSupport::axial: return "axial";
    case EndSupport::fixed: return "fixed";
    case EndSupport::pulled: return "pulled";
  }
  return "?";
}

const char* to_string(StepBasis basis) { return basis == StepBasis::bound ? "bound" : "eigenvalue"; }

FeSettings read_fe_settings(const Section& fe) {
  FeSettings settings;
  const auto degree = unsigned(fe.integer("degree", 1, 1, 2, "element degree: 1 = 8-node hexahedra (paper), 2 = 27-node"));
  PipeGeometry element;  // the default of the modes follows the degree (pipe_model.hpp)
  element.degree = degree;
  const bool incompatible_modes =
      fe.boolean("incompatible_modes", element.uses_incompatible_modes(),
                 "degree 1: add Wilson-Taylor internal bending modes, without which one element through the wall "
                 "locks and the ring is 3.7 times too stiff (default true for degree 1)");
  if (incompatible_modes && degree != 1)
    fe.fail("incompatible_modes", "is for degree 1 (eight-node) elements; 27-node elements do not lock");
  settings.density = fe.number("density", 940.0, casefile::positive(),
                               "pipe density, kg/m^3 (not in the paper: typical MDPE, ISO 4437 926-940)");
  settings.mass_scaling = fe.number("mass_scaling", 1.0, casefile::at_least(1.0),
                                    "factor on the pipe's inertia for a quasi-static run (the weight keeps "
                                    "`density`): the FE's stable step grows by its square root");
  settings.kinematics = fe.boolean("finite_strain", false, "total Lagrangian finite-strain kinematics")
                            ? Kinematics::finite_strain
                            : Kinematics::small_strain;

  const auto pipe = fe.optional_section("pipe");
  settings.pipe = pipe ? read_pipe(*pipe, degree) : PipeGeometry{};
  settings.pipe.degree = degree;
  settings.pipe.incompatible_modes = incompatible_modes;

  if (const auto material = fe.optional_section("material")) {
    settings.material = make_material(*material);
    material->finish();
  } else {
    settings.material = make_material(casefile::CaseFile::parse("", "defaults").root());
  }

  if (const auto s = fe.optional_section("damping")) {
    settings.damping.ratio = s->number("ratio", 0.2, casefile::non_negative(),
                                       "damping ratio of the reference mode (paper Table 2), dynamic relaxation");
    settings.damping.reference_frequency =
        s->number("reference_frequency", 0.0, casefile::non_negative(),
                  "angular frequency damped at `ratio`, rad/s; 0 = first axial mode of the pipe held at one end");
    settings.damping.local =
        s->number("local", 0.0, casefile::between(0.0, 0.99),
                  "Cundall's local non-viscous damping of the nodal forces (as YADE's grains, 0.2); damps the "
                  "pipe ringing against the grains at any frequency without dragging a steady pull");
    s->finish();
  }
  if (const auto s = fe.optional_section("timestep")) {
    settings.timestep.safety = s->number("safety", 0.9, casefile::between(1e-6, 1.0),
                                         "fraction of the stable step used (standalone runs)");
    settings.timestep.basis =
        s->text("basis", "bound", {"bound", "eigenvalue"},
                "what the stable step is: bound (eq. (10)-(11) with Gershgorin's bound, safe by construction) or "
                "eigenvalue (2 / sqrt(lambda_max) of the current tangent by Lanczos: the critical step itself)") ==
                "bound"
            ? StepBasis::bound
            : StepBasis::eigenvalue;
    settings.timestep.recompute_every = std::size_t(s->integer(
        "recompute_every", 0, 0, 100000000, "steps between re-evaluations of the stable step (0 = automatic)"));
    s->finish();
  }
  if (const auto s = fe.optional_section("supports")) {
    settings.leading_end = parse_support(s->text("leading_end", "pulled", {"pulled", "fixed", "axial", "free"},
                                                 "leading end (x = length): pulled by [fe.pull], fixed, axial "
                                                 "(u_x = 0 only) or free"));
    settings.trailing_end = parse_support(s->text("trailing_end", "free", {"free", "axial", "fixed"},
                                                  "trailing end (x = 0): free, axial (u_x = 0 only) or fixed"));
    s->refuse_unless("pulled_components", settings.leading_end == EndSupport::pulled,
                     s->path() + ".leading_end = \"" + to_string(settings.leading_end) + "\" (not pulled)");
    settings.pull.all_components =
        s->text("pulled_components", "axial", {"axial", "all"},
                "pulled face: only u_x prescribed (axial) or u_y = u_z = 0 as well (all)") == "all";
    s->finish();
  }
  if (const auto s = fe.optional_section("pull")) {
    const std::string not_pulled = std::string("fe.supports.leading_end = \"") + to_string(settings.leading_end) + "\" (not pulled)";
    for (const char* key : {"speed", "target_displacement", "start_time"})
      s->refuse_unless(key, settings.leading_end == EndSupport::pulled, not_pulled);
    settings.pull.speed = s->number("speed", 0.01, casefile::positive(), "pull speed of the leading-end face, m/s");
    settings.pull.target_displacement = s->number("target_displacement", 0.015, casefile::non_negative(),
                                                  "leading-end displacement to pull to, m (paper: 15 mm)");
    settings.pull.start_time = s->number("start_time", 0.0, casefile::non_negative(), "time the pull starts, s");
    s->finish();
  }
  if (const auto s = fe.optional_section("loads")) {
    settings.loads.axial_shear = s->number("axial_shear", 0.0, casefile::any(),
                                           "uniform axial traction on the outer surface, Pa (+x along the pull)");
    settings.loads.end_force = s->number("end_force", 0.0, casefile::any(),
                                         "axial force spread over the leading-end face, N (+x)");
    settings.loads.self_weight = s->boolean("self_weight", false, "apply the pipe's own weight");
    s->refuse_unless("gravity", settings.loads.self_weight, s->path() + ".self_weight = false (no weight applied)");
    const auto g = s->numbers("gravity", {0.0, 0.0, -9.81}, 3, "gravity vector, m/s^2");
    std::copy(g.begin(), g.end(), settings.loads.gravity.begin());
    settings.loads.ramp_time = s->number("ramp_time", 0.0, casefile::non_negative(),
                                         "time over which prescribed loads grow linearly from zero, s");
    s->finish();
  }
  if (const auto s = fe.optional_section("run")) {
    settings.run.duration = s->number("duration", 0.0, casefile::non_negative(),
                                      "simulated time of a standalone run, s (0 = automatic)");
    settings.run.relaxed_tolerance =
        s->number("relaxed_tolerance", 1e-4, casefile::non_negative(),
                  "standalone runs stop once loading is complete and |P - f_int| < tolerance * |P| (0 = never)");
    s->finish();
  }
  if (const auto s = fe.optional_section("output")) {
    settings.output.gauge_distance =
        s->number("gauge_distance", 0.1, casefile::non_negative(),
                  "distance of the strain gauge from the leading end, m (outer surface, circumference mean)");
    settings.output.profiles_at = s->numbers("profiles_at", {0.002, 0.005, 0.010, 0.014}, 0,
                                             "leading-end displacements at which profiles are written, m",
                                             casefile::non_negative());
    settings.output.series_interval =
        s->number("series_interval", 0.0, casefile::non_negative(), "time between time-series samples, s (0 = auto)");
    s->finish();
  } else {
    settings.output.profiles_at = {0.002, 0.005, 0.010, 0.014};
  }
  if (const auto s = fe.optional_section("asce")) {
    // The soil of eq. 15 is the paper's test soil (Table 1), not the DEM's
    // grains, whose own friction and unit weight are other numbers.
    const AsceInputs paper;
    settings.asce.unit_weight = s->number("unit_weight", paper.unit_weight, casefile::positive(),
                                          "unit weight gamma' of the soil in eq. 15, N/m^3 (paper Table 1)");
    settings.asce.burial_depth = s->number("burial_depth", paper.burial_depth, casefile::positive(),
                                           "depth H of the pipe axis below the surface in eq. 15, m (paper section 3)");
    settings.asce.soil_friction_angle =
        s->number("soil_friction_angle", paper.soil_friction_angle, casefile::between(0.0, 89.0),
                  "friction angle phi of the soil in eq. 15, degrees (paper Table 1)");
    settings.asce.interface_factor =
        s->number("interface_factor", paper.interface_factor, casefile::between(0.0, 1.0),
                  "f in the interface friction angle delta = f phi of eq. 15 (ASCE 1984: 0.6 for polyethylene)");
    s->finish();
  }
  if (settings.output.gauge_distance > settings.pipe.length)
    fe.fail("output", "gauge_distance is longer than the pipe");
  fe.finish();
  return settings;
}

double damping_coefficient(const FeSettings& settings) {
  double omega = settings.damping.reference_frequency;
  if (omega == 0.0) {
    // The model's own first mode: with mass scaling the damping stays the
    // same fraction of critical for the scaled mass.
    const double wave_speed = std::sqrt(settings.material->initial_youngs_modulus() / settings.inertial_density());
    omega = 3.14159265358979323846 / (2.0 * settings.pipe.length) * wave_speed;
  }
  return 2.0 * settings.damping.ratio * omega;
}

}  // namespace fdcosim::fe
