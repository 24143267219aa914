// Leapfrog integration of the spheres with gravity and YADE's local
// non-viscous damping (NewtonIntegrator, dampGravity = true, 2023.02a):
//   a = F/m + g;  a_k ← a_k (1 − λ sign(a_k (v_k + a_k dt/2)))   (each component k)
//   v(t+dt/2) = v(t−dt/2) + dt a;   x(t+dt) = x(t) + dt v(t+dt/2)
// and the same for the angular velocity with α = T/I (spheres: the spherical
// integrator, orientation is not tracked). λ = local_damping (default 0.2).
#pragma once

#include <fdcosim/dem/engine/energy.hpp>
#include <fdcosim/dem/engine/particles.hpp>

namespace fdcosim::dem {

struct IntegratorSettings {
  Vec3 gravity{0.0, 0.0, -9.81};
  double local_damping = 0.2;  ///< λ
};

/// What a pass of the integrator measured over its slots.
struct IntegrationExtremes {
  /// The largest squared distance of a new position from reference_position
  /// (the Verlet criterion), infinite for a non-finite position; 0 without it.
  double max_displacement2 = 0.0;
  /// The largest squared translational speed after the step, m²/s² (the
  /// runaway-grain guard, Simulation::set_overlap_limit).
  double max_speed2 = 0.0;
};

/// Advances slots [begin, end) by one step. When `energy` is non-null, adds
/// the damping loss, the gravity work and the kinetic energy (half-step
/// velocities) of these slots to it (see energy.hpp). With
/// `reference_position` (indexed by slot, e.g. the positions at the last
/// neighbour rebuild) it measures the largest squared distance of a new
/// position from it, in the same pass so that the positions are not read
/// from memory twice; the largest speed always.
IntegrationExtremes integrate_leapfrog(ParticleStore& particles, std::size_t begin, std::size_t end, double dt,
                          const IntegratorSettings& settings, EnergyLedger* energy,
                          const Vec3* reference_position = nullptr);

/// YADE's PWaveTimeStep: min over spheres of r / sqrt(E / ρ).
double p_wave_timestep(const ParticleStore& particles, const class MaterialTable& materials);

/// Contact-stiffness criterion: min over spheres of sqrt(m / K), with K = 2 E r
/// (eq. 4) the stiffness of one sphere against a rigid wall, the stiffest
/// single contact a sphere can have (a sphere–sphere contact is softer, eq. 3).
double contact_timestep(const ParticleStore& particles, const class MaterialTable& materials);

}  // namespace fdcosim::dem
