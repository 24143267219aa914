// The sphere–sphere contact law on a block of contacts at once: one array
// per quantity and one element ("lane") per contact, so that the compiler
// evaluates several contacts per SIMD instruction (some 250 floating-point
// operations per contact, with three square roots and two divisions).
//
// Each lane calls the law's one definition (contact_law.hpp, namespace law:
// the sphere–sphere kinematics, the stiffnesses of eq. 3–4 and 8, and
// eq. 2, 5–7 with YADE's twisting spring) in its branch-free form: the
// Coulomb and rolling limits and the rolling and twisting parts become
// selects between values every lane computes, so a lane that does not slide
// keeps its rotated F_T exactly, as a wall contact does.
// tests/dem/test_contact_law_lanes.cpp holds the two forms to each other over
// random contact states (to 1e-11: the FMA's rounding).
#pragma once

#include <fdcosim/dem/engine/contact_law.hpp>
#include <fdcosim/dem/engine/material.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>

namespace fdcosim::dem::lanes {

/// Contacts per block: two AVX-512 or four AVX2 registers of doubles; the
/// block's arrays (a few KiB) stay in L1.
inline constexpr int kLanes = 16;

/// The pair's properties of every lane (contact_stiffness's inputs). In a
/// scene whose particles share one material they are set once.
struct alignas(64) PairParameters {
  double stiffness_ratio[kLanes];     ///< α = K_T / K_N
  double tan_friction[kLanes];        ///< tan μ (eq. 5)
  double rolling_stiffness[kLanes];   ///< β_r; 0: no rolling resistance
  double rolling_lever_yade[kLanes];  ///< 1: r1 r2 (YADE), 0: ((r1+r2)/2)² (eq. 8)
  double rolling_limit[kLanes];       ///< η_r; < 0: unlimited
  double rolling_limit_yade[kLanes];  ///< 1: min(r1, r2) (YADE), 0: (r1+r2)/2 (eq. 7)
  double twisting_stiffness[kLanes];  ///< α_tw; 0: no twisting moment
  double twisting_limit[kLanes];      ///< η_tw; < 0: unlimited

  /// Lane e gets the properties of `pair`.
  void set(int e, const PairProperties& pair, double tan_mu) {
    stiffness_ratio[e] = pair.stiffness_ratio;
    tan_friction[e] = tan_mu;
    rolling_stiffness[e] = pair.rolling ? pair.rolling_stiffness : 0.0;
    rolling_lever_yade[e] = pair.rolling_stiffness_form == RollingStiffness::yade ? 1.0 : 0.0;
    rolling_limit[e] = pair.rolling ? pair.rolling_limit : -1.0;
    rolling_limit_yade[e] = pair.rolling_limit_form == RollingLimit::yade ? 1.0 : 0.0;
    twisting_stiffness[e] = pair.twisting ? pair.twisting_stiffness : 0.0;
    twisting_limit[e] = pair.twisting ? pair.twisting_limit : -1.0;
  }
};

/// One block of touching sphere pairs (body 1 = the row's sphere, body 2 its
/// partner; notation of contact_law.hpp).
struct alignas(64) PairBlock {
  // in: geometry and motion
  double bx[kLanes], by[kLanes], bz[kLanes];     ///< branch x2 − x1
  double d2[kLanes];                             ///< |branch|² < (r1 + r2)²
  double dvx[kLanes], dvy[kLanes], dvz[kLanes];  ///< v2 − v1 (half step)
  double w1x[kLanes], w1y[kLanes], w1z[kLanes];
  double w2x[kLanes], w2y[kLanes], w2z[kLanes];
  double r1[kLanes], r2[kLanes];
  double k1[kLanes], k2[kLanes];                 ///< K_i = 2 E_i r_i (eq. 4)
  // in and out: the history (ContactHistory)
  double ftx[kLanes], fty[kLanes], ftz[kLanes];  ///< F_T
  double mrx[kLanes], mry[kLanes], mrz[kLanes];  ///< M_r
  double mt[kLanes];                             ///< twisting moment
  // out
  double f1x[kLanes], f1y[kLanes], f1z[kLanes];  ///< force on 1 (−F_N n − F_T)
  double t1x[kLanes], t1y[kLanes], t1z[kLanes];  ///< torque on 1
  double t2x[kLanes], t2y[kLanes], t2z[kLanes];  ///< torque on 2
  // out, energy bookkeeping only (contact_elastic_energy, dissipation)
  double elastic_normal[kLanes], elastic_tangential[kLanes], elastic_rolling[kLanes];
  double friction_dissipation[kLanes], rolling_dissipation[kLanes];

  /// Lanes hold a harmless touching pair until the first block is gathered
  /// (a partly filled block computes its stale lanes too, see compute()).
  PairBlock() {
    std::fill(std::begin(bx), std::end(bx), 0.0);
    std::fill(std::begin(by), std::end(by), 0.0);
    std::fill(std::begin(bz), std::end(bz), 1.0);
    std::fill(std::begin(d2), std::end(d2), 1.0);
    for (double* a : {dvx, dvy, dvz, w1x, w1y, w1z, w2x, w2y, w2z, ftx, fty, ftz, mrx, mry, mrz, mt})
      std::fill(a, a + kLanes, 0.0);
    for (double* a : {r1, r2, k1, k2}) std::fill(a, a + kLanes, 1.0);
  }
};

/// Lane e of a block: the law's branch-free form on that contact. A
/// function of its own, so that its structs are the callee's locals: inside
/// the `omp simd` loop itself they would be privatised as per-lane arrays
/// (OpenMP's lowering runs before inlining), and stored to with scatters
/// the vectoriser refuses.
template <bool Rolling, bool Twisting, bool Energy>
FDCOSIM_DEM_INLINE void compute_lane(PairBlock& b, const PairParameters& p, double dt, int e) {
  const double r1 = b.r1[e], r2 = b.r2[e];
  const law::Kinematics k = law::sphere_sphere_kinematics(
      {b.bx[e], b.by[e], b.bz[e]}, std::sqrt(b.d2[e]), r1, r2, {b.dvx[e], b.dvy[e], b.dvz[e]},
      {b.w1x[e], b.w1y[e], b.w1z[e]}, {b.w2x[e], b.w2y[e], b.w2z[e]}, dt);
  const law::PairValues pair{p.stiffness_ratio[e],    p.tan_friction[e],       p.rolling_stiffness[e],
                             p.rolling_lever_yade[e] != 0.0, p.rolling_limit[e], p.rolling_limit_yade[e] != 0.0,
                             p.twisting_stiffness[e], p.twisting_limit[e]};
  const double k1 = b.k1[e], k2 = b.k2[e];
  const ContactStiffness s = law::stiffness(pair, k1 * k2 / (k1 + k2), r1, r2);  // eq. 3
  law::History h{{b.ftx[e], b.fty[e], b.ftz[e]}, {b.mrx[e], b.mry[e], b.mrz[e]}, b.mt[e]};
  const law::Response r = law::evaluate<Rolling, Twisting, true>(k, s, h);
  b.ftx[e] = h.shear_force.x, b.fty[e] = h.shear_force.y, b.ftz[e] = h.shear_force.z;
  if constexpr (Rolling) b.mrx[e] = h.rolling_moment.x, b.mry[e] = h.rolling_moment.y, b.mrz[e] = h.rolling_moment.z;
  if constexpr (Twisting) b.mt[e] = h.twisting_moment;
  if constexpr (Energy) {
    const law::ElasticEnergy held = law::elastic_energy(s, k.overlap, h);
    b.friction_dissipation[e] = r.friction_dissipation;
    b.rolling_dissipation[e] = r.rolling_dissipation;
    b.elastic_normal[e] = held.normal;
    b.elastic_tangential[e] = held.tangential;
    b.elastic_rolling[e] = (Rolling ? held.rolling : 0.0) + (Twisting ? held.twisting : 0.0);
  }
  // torques from the lever arms to the contact point in the middle of the
  // overlap: body 1's arm +(r1 − Δ/2) n carries f1, body 2's −(r2 − Δ/2) n
  // carries −f1; the couple is +c on 2 and −c on 1
  const double arm1 = r1 - 0.5 * k.overlap, arm2 = r2 - 0.5 * k.overlap;
  const law::V3 n_cross_f = law::cross(k.normal, r.force_on_1);
  const law::V3 t1 = arm1 * n_cross_f - r.couple_on_2, t2 = arm2 * n_cross_f + r.couple_on_2;
  b.f1x[e] = r.force_on_1.x, b.f1y[e] = r.force_on_1.y, b.f1z[e] = r.force_on_1.z;
  b.t1x[e] = t1.x, b.t1y[e] = t1.y, b.t1z[e] = t1.z;
  b.t2x[e] = t2.x, b.t2y[e] = t2.y, b.t2z[e] = t2.z;
}

/// Evaluates all kLanes lanes (the loop has a fixed trip count, so every
/// lane runs the same vector code and a contact's result does not depend on
/// its position in the block; lanes past the caller's count are ignored).
template <bool Rolling, bool Twisting, bool Energy>
FDCOSIM_DEM_INLINE void compute(PairBlock& b, const PairParameters& p, double dt) {
#pragma omp simd
  for (int e = 0; e < kLanes; ++e) compute_lane<Rolling, Twisting, Energy>(b, p, dt, e);
}

/// compute<Rolling, Twisting, Energy> for the variant 4 Rolling + 2 Twisting
/// + Energy, as the pair kernel runs it (simulation.cpp: compiled for the
/// processor's best x86-64 level); tests/dem/test_contact_law_lanes.cpp
/// holds it to the scalar pieces of contact_law.hpp.
void compute_block(PairBlock& block, const PairParameters& parameters, double dt, int variant);

}  // namespace fdcosim::dem::lanes
