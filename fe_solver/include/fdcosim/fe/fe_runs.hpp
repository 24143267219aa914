// The two ways fdcosim-fe runs a case.
//
// Standalone (`fdcosim-fe --case CASE --out DIR`): the case's own loads
// (pull, surface shear, end force, weight) until [fe.run] duration, or
// earlier once all loading is applied and the pipe has relaxed.
//
// Coupled (`fdcosim-fe --case CASE --endpoint EP --out DIR`): a participant
// of the coupler (protocol/ ParticipantLink): hello with the eq. (10)-(11)
// stable step and the outer-surface mesh; then per coupling step n: send
// the interface node positions X + u and velocities (the last half-step
// velocity of central differences) with the monitor {leading-end
// displacement, pull force}, receive the nodal forces, advance `subcycles`
// FE steps of dt / subcycles holding them. A stable step that shrinks (a
// stiffening material) is reported with a timestep update. At the top of a
// step the coupler asked a checkpoint of, the FE writes its part
// (coupled_checkpoint.hpp); a resumed run restores it and continues from
// that step.
#pragma once

#include <filesystem>
#include <string>

namespace fdcosim::fe {

/// Both return the process exit status; errors are printed to stderr.
int run_standalone(const std::filesystem::path& case_path, const std::filesystem::path& output_dir);
int run_coupled(const std::filesystem::path& case_path, const std::string& endpoint,
                const std::filesystem::path& output_dir);

}  // namespace fdcosim::fe
