// Incompatible modes for the eight-node hexahedron (Wilson, Taylor, Doherty &
// Ghaboussi 1973; Taylor, Beresford & Wilson 1976): why and how.
//
// Why: the paper's pipe has one trilinear element through its 10.3 mm wall.
// Such an element cannot bend without shearing, so the ring (ovalisation)
// stiffness that Hoeg's pressures depend on (paper Table 3) comes out 3.7
// times too stiff (tests/fe/test_ring_bending.cpp). Three internal "bubble"
// modes per displacement component restore the bending field the element
// lacks, at almost the cost of the plain element.
//
// How: the displacement gradient at a quadrature point gains
//     H~_iJ = sum_k alpha_ik G_kJ,
//     G_kJ  = (det J0 / det J) dN_k/dxi_k (J0^-1)_kJ,   N_k = 1 - xi_k^2,
// with J0 the Jacobian at the element centre. Taylor's factor det J0 / det J
// makes int G dV = 0 exactly, so a uniform strain leaves alpha at zero (the
// patch test passes on distorted elements). The nine alpha of an element
// are internal: they are chosen so that the element is in equilibrium in
// them, R_ik = int P_iJ G_kJ dV = 0, and never reach the global system.
//
// The explicit loop solves R = 0 element by element with the elastic
// matrices of the initial state (K_aa = int G C0 G, K_au = int G C0 grad N):
//     predictor  alpha += -K_aa^-1 (R_previous + K_au du),
//     corrector  alpha += -K_aa^-1 R(alpha)  until |R| <= tolerance |f_e|.
// For the linear law under small strain the predictor is the exact static
// condensation and no corrector is needed; softening laws (Kondner, C <= C0)
// converge monotonically. The condensed element is softer than the plain
// one, so the plain element's stable step (eq. 10-11) stays safe.
#pragma once

#include <fdcosim/fe/pipe_model.hpp>

#include <vector>

namespace fdcosim::fe {

/// Internal modes of one element: three bubbles for each of three components.
constexpr unsigned kIncompatibleModes = 9;

/// The elastic matrices of every element's internal modes, for isotropic
/// elasticity (lambda, mu) of the initial state.
struct IncompatibleModeMatrices {
  std::vector<double> mode_stiffness_inverse;  // [element][9][9]: K_aa^-1
  std::vector<double> mode_coupling;           // [element][9][8 * 3]: K_au
};

/// Requires model.enhanced_gradients (an eight-node model built with
/// incompatible modes).
IncompatibleModeMatrices build_incompatible_mode_matrices(const PipeModel& model, double lambda, double mu);

}  // namespace fdcosim::fe
