// The average (Love–Weber) stress of a granular volume from its contacts:
//
//   σ_ij = (1/V) Σ_c f_i^c l_j^c
//
// over every contact c in the volume V, with l^c the branch vector from the
// centre of the first body to the centre of the second and f^c the force the
// first body exerts on the second (Love 1927; Christoffersen, Mehrabadi and
// Nemat-Nasser 1981). With that orientation a compressive contact adds a
// positive term, i.e. the result is compression-positive, the soil-mechanics
// convention. A particle–wall contact enters with the wall as second body and
// the contact point as its "centre": l = contact point − particle centre,
// f = force of the particle on the wall. Counting those too, the average over
// a sample in static equilibrium equals the traction its boundary carries
// (the moment of each particle's force balance vanishes), which is what lets
// the wall stresses of a triaxial test be checked against the contacts inside.
//
// Independent of the DEM's data structures: callers feed contacts one by one.
#pragma once

#include <Eigen/Core>

#include <fdcosim/dem/engine/communicator.hpp>

namespace fdcosim::dem {

/// Sums f ⊗ l over contacts; `stress(volume)` gives the average stress.
class AverageStressAccumulator {
 public:
  /// One contact: `force_on_second` is the force of the first body on the
  /// second, `branch` points from the first body's centre to the second's.
  void add_contact(const Eigen::Vector3d& force_on_second, const Eigen::Vector3d& branch) {
    moment_sum_.noalias() += force_on_second * branch.transpose();
    ++n_contacts_;
  }

  /// A particle touching a boundary: `force_on_boundary` is the force of the
  /// particle on the wall, `contact_point − particle_centre` the branch.
  void add_boundary_contact(const Eigen::Vector3d& force_on_boundary,
                            const Eigen::Vector3d& particle_centre,
                            const Eigen::Vector3d& contact_point) {
    add_contact(force_on_boundary, contact_point - particle_centre);
  }

  /// Symmetric part of (1/V) Σ f ⊗ l, Pa, compression positive. The
  /// antisymmetric part vanishes when every particle is in moment equilibrium.
  Eigen::Matrix3d stress(double volume) const;

  /// Largest entry of the antisymmetric part relative to the largest of the
  /// symmetric one: a measure of how far from equilibrium the sample is.
  double asymmetry() const;

  long n_contacts() const { return n_contacts_; }
  /// A distributed run: the sums of every rank (collective).
  void sum_over(Communicator& communicator);

 private:
  Eigen::Matrix3d moment_sum_ = Eigen::Matrix3d::Zero();
  long n_contacts_ = 0;
};

}  // namespace fdcosim::dem
