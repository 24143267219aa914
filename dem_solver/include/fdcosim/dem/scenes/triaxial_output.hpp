// What a triaxial run leaves in its output folder:
//   summary.json  the macro properties (peak and residual friction angle,
//                 initial Young's modulus, Poisson's ratio, dilation angle),
//                 the checks (isotropic and lateral stress errors, wall vs
//                 contact stress), the sample and the wall time;
//   triaxial.h5   the histories: /shear (axial and volumetric strain, σ1,
//                 σ3, q, the six wall stresses, the Love–Weber stress tensor
//                 of the contacts, porosity, coordination number, unbalanced
//                 force) and /consolidation (the preparation stages).
// Read by tools/plot_triaxial.py. Compression positive, SI units.
#pragma once

#include "fdcosim/dem/scenes/triaxial_scene.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <string>

namespace fdcosim::dem {

// The three checks of the stress measure, each the largest over the shear
// samples after the first 0.1 % of axial strain (the platens' start is a
// transient), per axis relative to that axis' wall stress (the mean of its two
// walls), all at the instant the step's forces were evaluated
// (TriaxialCell::StressBalance):

/// |σ_LW,ii / σ_wall,i − 1|: the wall stress against the contact (Love–Weber)
/// stress of the sample; at rest they agree to the share of the unbalanced
/// forces below.
double wall_contact_stress_mismatch(const TriaxialResult& result);

/// Mean of σ_LW,ii / σ_wall,i − 1 per axis over the same samples: the
/// systematic part of the difference (the local damping's drag on the mean
/// motion: positive on the dilating lateral axes, negative on the axial one).
Eigen::Vector3d wall_contact_stress_offset(const TriaxialResult& result);

/// The same at rest after the compression (TriaxialSettings::rest_after_shear):
/// the static state, where the two must agree to the unbalanced forces left
/// at rest.
double static_wall_contact_stress_mismatch(const TriaxialResult& result);

/// |σ_unbalanced,ii / σ_wall,i|: how far from static equilibrium the sample
/// is, as a stress (the moment of the particles' net forces about the centre).
double unbalanced_stress_share(const TriaxialResult& result);

/// |(σ_LW,ii − σ_unbalanced,ii) / σ_wall,i − 1|: the identity that holds
/// exactly whatever the sample does; above rounding it means the measure is
/// wrong (a contact missing, the wrong volume, branch or force).
double stress_balance_residual(const TriaxialResult& result);

/// The summary as JSON text.
std::string triaxial_summary_json(const TriaxialResult& result, const TriaxialSettings& settings);

/// Writes summary.json and triaxial.h5 into `folder` (created if needed).
void write_triaxial_results(const TriaxialResult& result, const TriaxialSettings& settings,
                            const std::filesystem::path& folder);

}  // namespace fdcosim::dem
