#include "fdcosim/coupler/settings.hpp"

#include <algorithm>

namespace fdcosim::coupler {

bool CaseSettings::has(protocol::Role role) const {
  return std::find(participants.begin(), participants.end(), role) != participants.end();
}

std::string to_string(Scheme scheme) {
  switch (scheme) {
    case Scheme::serial: return "serial";
    case Scheme::parallel: return "parallel";
    case Scheme::pipelined: return "pipelined";
  }
  return "?";
}

std::string lagged_scheme_refusal(Scheme scheme) {
  // Measured with `fdcosim study` (cases/pullout_quick/studies/lag.toml and the
  // same variants on tests/end_to_end/pullout_tiny.toml, two seeds):
  // docs/speed-vs-error.md. The mechanism: forces one or two steps late
  // against the stiff interface springs act as negative damping on the pipe.
  const std::string measured =
      scheme == Scheme::parallel
          ? "parallel changes the peak pull force by -11 % on cases/pullout_quick and +11 % on the tiny "
            "end-to-end case (+4.6 % and +7.6 % with lag_compensation)"
          : "pipelined goes unstable on cases/pullout_quick (the pipe surface jumps 0.8 mm in one step, with or "
            "without lag_compensation) and changes the tiny end-to-end case's peak by -30 % (-13 % compensated)";
  return "refused for a coupled run: its lag against the stiff interface springs acts as negative damping; " + measured +
         ", beyond the 2 % tolerance against serial. serial overlaps the two solvers' work and costs the same on "
         "one machine; set [coupling] accept_lag_error = true to run it anyway";
}

unsigned force_lag(Scheme scheme) { return scheme == Scheme::serial ? 0 : scheme == Scheme::parallel ? 1 : 2; }
unsigned position_lag(Scheme scheme) { return scheme == Scheme::pipelined ? 1 : 0; }

CaseSettings read_case_settings(const casefile::Section& root) {
  CaseSettings settings;
  const casefile::Section case_section = root.section("case");
  settings.name = case_section.required_text("name", {}, "name of the scene, used for the default output folder");
  if (settings.name.empty() || settings.name.find('/') != std::string::npos)
    case_section.fail("name", "expected a non-empty name without '/'");
  const auto names = case_section.texts("participants", {"fe", "dem"}, {"fe", "dem"},
                                        "the solvers this scene needs: [\"fe\", \"dem\"] couples both");
  for (const auto& name : names) {
    const protocol::Role role = *protocol::parse_role(name);
    if (settings.has(role)) case_section.fail("participants", "names " + name + " twice");
    settings.participants.push_back(role);
  }
  case_section.text("description", "", {}, "one line saying what the scene is for");
  case_section.skip({"stages"});  // the launcher's stage pipeline reads and checks it (stage_pipeline.hpp)
  case_section.finish();

  settings.output_dir = std::filesystem::path("results") / settings.name;
  if (auto output = root.optional_section("output")) {
    const std::string dir = output->text("dir", settings.output_dir.string(), {},
                                         "folder for every result of the run (relative: to the current folder)");
    if (dir.empty()) output->fail("dir", "expected a folder name");
    settings.output_dir = dir;
    output->finish();
  }
  return settings;
}

CouplingSettings read_coupling_settings(const casefile::Section& root, bool coupled) {
  CouplingSettings settings;
  const std::optional<casefile::Section> maybe_coupling = root.optional_section("coupling");
  if (!maybe_coupling) {
    if (coupled) root.section("coupling");  // throws: a coupled case needs its run length
    return settings;
  }
  const casefile::Section& coupling = *maybe_coupling;
  settings.endpoint = coupling.text("endpoint", "", {},
                                    "ZeroMQ endpoint the coupler binds, exactly: empty for ipc in the output folder, "
                                    "tcp://ADDRESS:5555 (the coupler host's own address) to let solvers on other "
                                    "hosts connect; tcp://0.0.0.0:5555 listens on every interface");
  if (!settings.endpoint.empty() && settings.endpoint.rfind("ipc://", 0) != 0 &&
      settings.endpoint.rfind("tcp://", 0) != 0 && settings.endpoint.rfind("inproc://", 0) != 0)
    coupling.fail("endpoint", "expected an endpoint starting with ipc://, tcp:// or inproc://");
  const std::string scheme = coupling.text(
      "scheme", "serial", {"serial", "parallel", "pipelined"},
      "serial (Gauss-Seidel), parallel (Jacobi: the FE uses the DEM forces of the step before) or pipelined "
      "(the DEM sees the pipe one step late, the FE the forces two steps late, so no solver waits for the exchange)");
  settings.scheme = scheme == "serial" ? Scheme::serial : scheme == "parallel" ? Scheme::parallel : Scheme::pipelined;
  // Above 1 only for stability studies (cases/hard): the DEM's own
  // timestep_safety goes to 2 for the same reason.
  settings.safety = coupling.number("safety", settings.safety, casefile::Range{0.0, 2.0, false, true},
                                    "coupling dt as a fraction of the smaller stable step (YADE's default is 0.8; "
                                    "above 1 is past the solvers' stable steps, for stability studies)");
  settings.lag_compensation = coupling.boolean(
      "lag_compensation", false,
      "parallel / pipelined: extrapolate the DEM forces linearly over the lag, and (pipelined) send the DEM the FE "
      "positions advanced by dt times their velocity");
  if (settings.lag_compensation && settings.scheme == Scheme::serial)
    coupling.fail("lag_compensation", "meaningless with scheme = \"serial\", which has no lag (set parallel or pipelined, "
                                      "or leave lag_compensation out)");
  settings.accept_lag_error = coupling.boolean(
      "accept_lag_error", false,
      "run parallel or pipelined in a coupled case although their measured error passes the 2 % tolerance");
  // A permission, not a parameter: with serial it grants nothing and is kept,
  // so that --set coupling.scheme=serial works on a case that sets it.
  if (coupled && settings.scheme != Scheme::serial && !settings.accept_lag_error)
    coupling.fail("scheme", lagged_scheme_refusal(settings.scheme));
  settings.fe_subcycling = coupling.boolean("fe_subcycling", false,
                                            "let the FE subcycle inside a coupling step set by the DEM's stable step");
  if (coupling.has("n_steps"))
    settings.n_steps = static_cast<std::uint64_t>(
        coupling.integer("n_steps", 1, 1, std::int64_t{1} << 53, "number of coupling steps of the run"));
  if (coupling.has("end_time"))
    settings.end_time = coupling.required_number("end_time", casefile::positive(), "simulated end time, s");
  if (settings.n_steps && settings.end_time)
    coupling.fail("n_steps", "give either n_steps or end_time, not both");
  if (coupled && !settings.n_steps && !settings.end_time)
    coupling.fail("end_time", "missing: a coupled run needs its length, end_time (s) or n_steps");
  settings.timeout = coupling.number("timeout", settings.timeout, casefile::positive(),
                                     "seconds a participant may stay silent (longest solver step + output) "
                                     "before the run is stopped as hung");
  settings.startup_timeout = coupling.number("startup_timeout", settings.startup_timeout, casefile::positive(),
                                             "seconds to wait for every participant to connect");
  settings.trace = coupling.boolean("trace", false, "record every exchanged array to trace.h5 in the output folder");
  coupling.skip({"security"});  // read_security_settings, which resolves its paths against the case's folder
  coupling.finish();
  return settings;
}

CheckpointSettings read_checkpoint_settings(const casefile::Section& root) {
  CheckpointSettings settings;
  const std::optional<casefile::Section> section = root.optional_section("checkpoint");
  if (!section) return settings;
  settings.every_steps = static_cast<std::uint64_t>(section->integer(
      "every_steps", 0, 0, std::int64_t{1} << 53,
      "write a checkpoint at every coupling step that is a multiple of this (0: not by steps); a resumed run "
      "equals the run left alone bit for bit"));
  settings.every_seconds = section->number(
      "every_seconds", 0.0, casefile::Range{0.0, 1e9, true, true},
      "write a checkpoint at the first step begun this many wall-clock seconds after the last (0: not by time); "
      "the steps then depend on the machine's speed");
  settings.keep = static_cast<unsigned>(
      section->integer("keep", 2, 1, 1000, "complete checkpoints kept; older ones are removed"));
  section->finish();
  return settings;
}

void validate_top_level(const casefile::Section& root) {
  // [fe] and [dem] belong to the solvers (validated by their --check),
  // [checkpoint] to the coupler (read_checkpoint_settings), [placement] to
  // the launcher (placement.hpp);
  // [calibration] and [report] to the launcher's other commands, [stages]
  // to the launcher's stage pipeline (validated by read_stage_plans),
  // [ensemble] to the launcher (ensemble.hpp).
  root.skip({"fe", "dem", "calibration", "report", "stages", "checkpoint", "placement", "ensemble"});
  root.finish();
}

}  // namespace fdcosim::coupler
