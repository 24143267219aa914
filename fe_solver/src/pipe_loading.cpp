#include <fdcosim/fe/pipe_loading.hpp>

#include <algorithm>

namespace fdcosim::fe {
namespace {

std::vector<std::size_t> face_dofs(const std::vector<std::uint32_t>& nodes, bool axial_only) {
  std::vector<std::size_t> dofs;
  for (std::uint32_t n : nodes)
    for (unsigned c = 0; c < (axial_only ? 1u : 3u); ++c) dofs.push_back(3 * std::size_t(n) + c);
  return dofs;
}

}  // namespace

PipeLoading::PipeLoading(const PipeModel& model, const FeSettings& settings)
    : model_(model), settings_(settings), steady_load_(model.n_dofs(), 0.0) {
  const LoadSettings& loads = settings.loads;
  const double end_pressure = loads.end_force / model.cross_section_area;  // uniform over the face
  const double weight_per_inertial_mass = 1.0 / settings.mass_scaling;      // the weight is not scaled
  for (std::size_t n = 0; n < model.n_nodes; ++n) {
    steady_load_[3 * n] += loads.axial_shear * model.outer_surface_weights[n] +
                           end_pressure * model.leading_face_weights[n];
    if (loads.self_weight)
      for (unsigned c = 0; c < 3; ++c)
        steady_load_[3 * n + c] += weight_per_inertial_mass * model.lumped_mass[n] * loads.gravity[c];
  }
  leading_axial_dofs_ = face_dofs(model.leading_end_nodes, true);
}

void PipeLoading::apply_supports(ExplicitSolver& solver) const {
  auto hold = [&](const std::vector<std::uint32_t>& nodes, EndSupport support) {
    if (support == EndSupport::fixed || support == EndSupport::axial)
      solver.prescribe(face_dofs(nodes, support == EndSupport::axial), [](double) { return 0.0; });
  };
  hold(model_.trailing_end_nodes, settings_.trailing_end);
  if (settings_.leading_end == EndSupport::pulled) {
    const PullSettings pull = settings_.pull;
    solver.prescribe(face_dofs(model_.leading_end_nodes, true), [pull](double t) { return pull.displacement(t); });
    if (pull.all_components) {
      std::vector<std::size_t> transverse;
      for (std::uint32_t n : model_.leading_end_nodes)
        for (unsigned c = 1; c < 3; ++c) transverse.push_back(3 * std::size_t(n) + c);
      solver.prescribe(transverse, [](double) { return 0.0; });
    }
  } else {
    hold(model_.leading_end_nodes, settings_.leading_end);
  }
}

void PipeLoading::assemble(double time, const double* interface_forces, std::vector<double>& applied) const {
  const double factor = settings_.loads.factor(time);
  for (std::size_t d = 0; d < applied.size(); ++d) applied[d] = factor * steady_load_[d];
  if (!interface_forces) return;
  const auto& nodes = model_.interface.nodes;
  for (std::size_t m = 0; m < nodes.size(); ++m)
    for (unsigned c = 0; c < 3; ++c) applied[3 * std::size_t(nodes[m]) + c] += interface_forces[3 * m + c];
}

double PipeLoading::leading_end_displacement(const std::vector<double>& displacement) const {
  double sum = 0.0;
  for (std::size_t d : leading_axial_dofs_) sum += displacement[d];
  return sum / double(leading_axial_dofs_.size());
}

double PipeLoading::applied_fraction(double time) const {
  if (settings_.leading_end == EndSupport::pulled)
    return settings_.pull.target_displacement > 0.0
               ? settings_.pull.displacement(time) / settings_.pull.target_displacement
               : 1.0;
  return settings_.loads.factor(time);
}

bool PipeLoading::loading_complete(double time) const {
  const bool ramp_done = time >= settings_.loads.ramp_time;
  const bool pull_done = settings_.leading_end != EndSupport::pulled || time >= settings_.pull.end_time();
  return ramp_done && pull_done;
}

}  // namespace fdcosim::fe
