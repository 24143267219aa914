#include <fdcosim/case/case_reader.hpp>
#include <fdcosim/fe/coupled_checkpoint.hpp>
#include <fdcosim/fe/coupled_step.hpp>
#include <fdcosim/fe/fe_runs.hpp>
#include <fdcosim/fe/run_recorder.hpp>
#include <fdcosim/protocol/participant_link.hpp>

#include <array>
#include <iostream>
#include <optional>

namespace fdcosim::fe {
namespace {

// The shift from the FE model's frame (axis at y = z = 0) to the coupled
// scene's frame ([fe.pipe] axis_position).
std::array<double, 3> scene_offset(const PipeModel& model) {
  return {0.0, model.geometry.axis_y, model.geometry.axis_z};
}

protocol::InterfaceMesh interface_mesh(const PipeModel& model) {
  protocol::InterfaceMesh mesh;
  const auto offset = scene_offset(model);
  for (std::uint32_t node : model.interface.nodes) {
    mesh.node_ids.push_back(node);
    for (unsigned c = 0; c < 3; ++c)
      mesh.coordinates.push_back(model.reference_positions[3 * node + c] + offset[c]);
    mesh.node_masses.push_back(model.lumped_mass[node]);
  }
  for (const auto& quad : model.interface.quads) mesh.quads.insert(mesh.quads.end(), quad.begin(), quad.end());
  return mesh;
}

// Interface node positions X + u and velocities into `positions`/`velocities`.
void gather_interface(const PipeModel& model, const ExplicitSolver& solver, std::vector<double>& positions,
                      std::vector<double>& velocities) {
  const auto& nodes = model.interface.nodes;
  const auto offset = scene_offset(model);
  for (std::size_t m = 0; m < nodes.size(); ++m)
    for (unsigned c = 0; c < 3; ++c) {
      const std::size_t d = 3 * std::size_t(nodes[m]) + c;
      positions[3 * m + c] = model.reference_positions[d] + offset[c] + solver.displacement()[d];
      velocities[3 * m + c] = solver.velocity()[d];
    }
}

// What a stopped or failed run has computed goes into its results, if the
// disk lets it: an error here (a full disk, the cause of the stop perhaps)
// is said, and the stop's own reason is what the process ends with.
void finish_after_failure(PipeSimulation& simulation, RunRecorder& recorder, const std::string& label) {
  try {
    simulation.complete_step();
    recorder.finish(label);
  } catch (const std::exception& error) {
    std::cerr << "fdcosim-fe: error: the results could not be completed: " << error.what() << "\n";
  }
}

}  // namespace

int run_coupled(const std::filesystem::path& case_path, const std::string& endpoint,
                const std::filesystem::path& output_dir) {
  const casefile::CaseFile file = casefile::CaseFile::load(case_path);
  // The coupler sets the FE's step from its stable step (HELLO; [fe.timestep]
  // basis) and [coupling] safety; the standalone run's fraction is not used.
  if (const auto timestep = file.root().section("fe").optional_section("timestep"))
    timestep->refuse_unless("safety", false,
                            "a coupled run, whose coupler sets the FE's step from its stable-step bound and "
                            "[coupling] safety (and fe_subcycling)");
  const protocol::LinkOptions link_options = protocol::link_options_of_case(file, protocol::Role::fe);  // keys first
  PipeSimulation simulation(read_fe_settings(file.root().section("fe")));
  simulation.set_step_owned_by_coupler(true);
  const PipeModel& model = simulation.model();
  protocol::ParticipantLink link(protocol::Role::fe, endpoint, "fdcosim-fe", FDCOSIM_VERSION, link_options);
  const protocol::InterfaceMesh mesh = interface_mesh(model);
  const protocol::StartInfo start = link.hello(simulation.last_stable_step(), &mesh);
  const std::filesystem::path directory = output_dir.empty() ? std::filesystem::path(start.output_dir) : output_dir;

  // A resume that fails is reported to the coupler, which stops the run.
  const auto reporting_failure = [&](auto&& work) {
    try {
      work();
    } catch (const std::exception& error) {
      link.send_error(error.what());
      throw;
    }
  };
  // A resumed run continues the results file its checkpoint kept (a killed
  // run may have left its own torn). The recorder writes nothing into a
  // continued file; its state is restored with the rest.
  std::optional<ResultsWriter> writer;
  reporting_failure([&] {
    if (!start.resumed()) {
      writer.emplace(directory, model);
      writer->run_attribute("mode", "coupled");
      writer->run_attribute("case", file.file().string());
      return;
    }
    restore_results_file(start.resume_file, directory);
    writer.emplace(directory, model, read_checkpoint_results_state(start.resume_file));
  });
  RunRecorder recorder(simulation, *writer, std::max(start.end_time / 2000.0, start.dt));
  const std::size_t n_interface = model.interface.nodes.size();
  CoupledLoopState loop = CoupledLoopState::fresh(n_interface);
  double t = 0.0;
  std::uint64_t n = 0;
  if (start.resumed()) {
    reporting_failure([&] {
      read_coupled_checkpoint(start.resume_file, start.resume_step, start.resume_time, simulation, loop, recorder);
    });
    n = start.resume_step;
    t = start.resume_time;  // exactly as the checkpoint stored it
    std::cout << "fdcosim-fe: resumed at step " << n << " (t = " << t << " s) from " << start.resume_file
              << std::endl;
  }
  std::cout << "fdcosim-fe: coupled at " << endpoint << ": dt = " << link.dt() << " s, " << link.subcycles()
            << " FE substeps (" << link.dt() / link.subcycles() / simulation.last_stable_step()
            << " x the stable step), " << link.n_steps() << " steps, stable step " << simulation.last_stable_step()
            << " s (basis " << to_string(simulation.settings().timestep.basis) << ")" << std::endl;
  std::vector<double> positions(3 * n_interface), velocities(3 * n_interface);
  try {
    for (; n < link.n_steps(); ++n) {
      // The state of the start of step n, before any of its work (f_int(u_n)
      // still pending).
      if (const auto request = link.checkpoint_due(n))
        link.report_checkpoint(
            n, t, write_coupled_checkpoint(request->directory, n, t, simulation, loop, recorder, *writer));
      gather_interface(model, simulation.solver(), positions, velocities);
      link.send_positions(n, t, positions, velocities, {simulation.leading_end_displacement(), loop.monitor_pull_force});
      complete_coupling_state(simulation, recorder, loop, n);
      const protocol::ForcesData forces = link.receive_forces(n, t);
      if (forces.forces.size() != 3 * n_interface)
        throw std::runtime_error("coupler sent " + std::to_string(forces.forces.size()) + " force values, expected " +
                                 std::to_string(3 * n_interface));
      const bool shrank =
          advance_coupling_step(simulation, recorder, loop, forces.forces.data(), n, t, link.dt(), link.subcycles());
      t += link.dt();
      if (shrank) link.send_timestep_update(n, t, simulation.last_stable_step());
    }
    simulation.complete_step();
    recorder.record();
    link.send_done(link.n_steps(), t);
  } catch (const protocol::PeerStopped& stopped) {
    std::cerr << "fdcosim-fe: error: " << stopped.what() << "\n";
    finish_after_failure(simulation, recorder, "stopped by the coupler at step " + std::to_string(n));
    return 1;
  } catch (const std::exception& error) {
    link.send_error(error.what());
    finish_after_failure(simulation, recorder, "failed at step " + std::to_string(n));
    throw;
  }
  recorder.finish("end of run");
  std::cout << "fdcosim-fe: done after " << n << " coupling steps: pull force " << simulation.pull_force()
            << " N at leading-end displacement " << simulation.leading_end_displacement()
            << " m; kinetic energy at most " << 100.0 * recorder.largest_energy_ratio()
            << " % of the internal energy (t = " << recorder.largest_energy_ratio_time() << " s)" << std::endl;
  return 0;
}

}  // namespace fdcosim::fe
