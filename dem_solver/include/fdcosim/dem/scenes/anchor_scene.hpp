// The DEM speed benchmark scene (bench/anchor/README.md), built the way YADE
// 2023.02a builds it in bench/anchor/yade_step_bench.py, so that the two
// codes run the same physics: spheres from a packing, the six faces of its
// box as frictionless walls of the soil's modulus, the paper's contact law
// (Table 2: E = 150 MPa, K_T/K_N = 0.7, μ = 45°, β_r = 0.15, η_r = 1,
// ρ = 2720 kg/m³), gravity, local damping 0.2, dt = 0.5 × the p-wave step.
//
// YADE's forms of the law are used where they differ from the paper
// (material.hpp): rolling stiffness β_r r1 r2 K_T and limit η_r F_N min(r1,r2),
// the twisting spring of CohFrictMat (α_tw = 2, unlimited), and the box wall
// as a sphere of the particle's radius in eq. 3 (K_N = E r). With
// `paper_law` the paper's eq. 7–8, no twisting and rigid walls are used.
#pragma once

#include <fdcosim/dem/io/particle_io.hpp>
#include <fdcosim/dem/engine/simulation.hpp>

#include <memory>

namespace fdcosim::dem {

struct AnchorSceneOptions {
  int threads = 1;
  bool paper_law = false;
};

/// The scene for a packing with a known box (throws std::invalid_argument
/// when the packing has no box).
std::unique_ptr<Simulation> make_anchor_scene(const Packing& packing,
                                              const AnchorSceneOptions& options);

}  // namespace fdcosim::dem
