// The soil around the pipe, ring by ring: porosity, grain size and the
// average stress of coaxial annular bins about the pipe's axis (along x).
//
// What a zoned packing (packing.hpp ShellZone) must show: no gap, no denser
// or looser layer where the fine shell meets the coarse bulk, and a radial
// stress that carries across that boundary (equilibrium: the normal traction
// σ_rr is continuous across any surface inside a body at rest).
//
// Porosity: each sphere's volume is split among the bins by a fixed set of
// points filling it (552 lattice points, a deterministic quadrature that
// converges as the lattice is refined; tests/dem/test_packing_zoned.cpp
// checks it against a lattice packing's exact porosity).
// Stress: the Love–Weber average (stress_measure.hpp) of the contacts whose
// contact point lies in the bin, over the bin's volume; σ_rr and σ_θθ are
// taken in the cylindrical frame of each contact point.
#pragma once

#include "fdcosim/dem/engine/simulation.hpp"

#include <vector>

namespace fdcosim::dem {

struct RadialBin {
  double inner = 0.0, outer = 0.0;  ///< m from the axis
  double porosity = 1.0;
  std::size_t grains = 0;            ///< centres in the bin
  double mean_diameter = 0.0;        ///< of those grains, m
  double radial_stress = 0.0;        ///< σ_rr, Pa, compression positive
  double hoop_stress = 0.0;          ///< σ_θθ
  double vertical_stress = 0.0;      ///< σ_zz
  double mean_stress = 0.0;          ///< trace / 3
  std::size_t contacts = 0;
};

/// Bins of `width` from `inner` to `outer` (m from the axis through (y, z)
/// along x), over the axial span [x_min, x_max]. The bins must lie inside
/// the box's cross-section for the porosity to be of soil alone.
std::vector<RadialBin> radial_profile(const Simulation& simulation, double axis_y, double axis_z,
                                      double inner, double outer, double width, double x_min, double x_max);

}  // namespace fdcosim::dem
