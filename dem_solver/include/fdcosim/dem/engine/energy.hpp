// Energy bookkeeping of a DEM run: what the particles hold (kinetic, elastic
// in the contacts), what was lost (friction, rolling slip, local damping) and
// what was put in from outside (gravity, moving boundaries). The balance
//   kinetic + elastic + dissipated = initial + work of gravity + work of boundaries
// closes to the time-discretisation error; `balance_error()` is the
// difference, a test checks it over a deposition.
//
// Discrete definitions (leapfrog): kinetic energy uses the half-step
// velocities v(t+dt/2); every work and damping term of step n is
// dt F(t)·(v(t−dt/2) + v(t+dt/2))/2, so that the kinetic part of the balance
// is exact and only the elastic energy (a function of positions) carries the
// O(dt²) error of the scheme. Dissipation by Coulomb sliding and rolling slip
// is what the bodies' work on a slipping spring does not store
// (contact_law.hpp: slip_dissipation; YADE's plastic slip × limit force for
// steady sliding), and a contact that separates releases its springs'
// energy as dissipation (release_on_separation). Without that last term the
// balance of a frictional deposition drifts by ~(ω dt)² of every impact's
// energy, several per cent at dt = 0.5 × the p-wave step.
#pragma once

#include <cstdint>
#include <vector>

namespace fdcosim::dem {

struct EnergyLedger {
  // held now
  double kinetic_translational = 0.0;
  double kinetic_rotational = 0.0;
  double elastic_normal = 0.0;
  double elastic_tangential = 0.0;
  double elastic_rolling = 0.0;   ///< rolling and twisting springs
  // lost since the start (≥ 0)
  double friction_dissipated = 0.0;
  double rolling_dissipated = 0.0;
  double damping_dissipated = 0.0;
  // put in since the start (work done on the particles)
  double gravity_work = 0.0;
  double boundary_work = 0.0;
  /// kinetic + elastic at the start of the bookkeeping
  double initial = 0.0;

  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double elastic() const { return elastic_normal + elastic_tangential + elastic_rolling; }
  double dissipated() const {
    return friction_dissipated + rolling_dissipated + damping_dissipated;
  }
  double work() const { return gravity_work + boundary_work; }
  /// (kinetic + elastic + dissipated) − (initial + work): zero for exact bookkeeping.
  double balance_error() const { return kinetic() + elastic() + dissipated() - initial - work(); }

  /// Adds the per-thread increments of another ledger (dissipation, work and
  /// the held amounts, all additive).
  void add(const EnergyLedger& other);
  /// Zeroes the held amounts (they are recomputed every step).
  void clear_held();
};

/// One row of the energy time series.
struct EnergySample {
  std::int64_t step = 0;
  double time = 0.0;
  EnergyLedger ledger;
};

}  // namespace fdcosim::dem
