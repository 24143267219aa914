// The sphere–sphere contact law on a block of contacts at once: one array
// per quantity and one element ("lane") per contact, so that the compiler
// evaluates several contacts per SIMD instruction (some 250 floating-point
// operations per contact, with three square roots and two divisions).
//
// Each lane does the arithmetic of the scalar pieces in contact_law.hpp, in
// the same order: sphere_sphere_kinematics (YADE's ScGeom with
// avoidGranularRatcheting), contact_stiffness (eq. 3–4, 8) and
// evaluate_contact (eq. 2, 5–7 and YADE's twisting spring). Their branches
// (Coulomb limit, rolling limit, rolling and twisting present or not) become
// selects between values every lane computes, so a lane that does not slide
// keeps its rotated F_T exactly, as the scalar code does. Walls and triangle
// surfaces use the scalar pieces: a change of the contact law goes into both
// places, and tests/dem/test_contact_law_lanes.cpp holds the two to each
// other over random contact states (to 1e-11: the FMA's rounding).
#pragma once

#include <fdcosim/dem/contact_law.hpp>
#include <fdcosim/dem/material.hpp>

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

/// Evaluates all kLanes lanes (the loop has a fixed trip count, so every
/// lane runs the same vector code and a contact's result does not depend on
/// its position in the block; lanes past the caller's count are ignored).
template <bool Rolling, bool Twisting, bool Energy>
FDCOSIM_DEM_INLINE void compute(PairBlock& b, const PairParameters& p, double dt) {
  const double half_dt = 0.5 * dt;
#pragma omp simd
  for (int e = 0; e < kLanes; ++e) {
    // sphere_sphere_kinematics
    const double distance = std::sqrt(b.d2[e]);
    const double inv_distance = 1.0 / distance;
    const double nx = b.bx[e] * inv_distance, ny = b.by[e] * inv_distance,
                 nz = b.bz[e] * inv_distance;
    const double r1 = b.r1[e], r2 = b.r2[e];
    const double overlap = r1 + r2 - distance;  // eq. 1
    const double dvx = b.dvx[e], dvy = b.dvy[e], dvz = b.dvz[e];
    // the old branch over the new distance (second-order difference, see contact_law.hpp)
    const double ox = (b.bx[e] - dt * dvx) * inv_distance, oy = (b.by[e] - dt * dvy) * inv_distance,
                 oz = (b.bz[e] - dt * dvz) * inv_distance;
    const double frx = oy * nz - oz * ny, fry = oz * nx - ox * nz, frz = ox * ny - oy * nx;
    const double w1x = b.w1x[e], w1y = b.w1y[e], w1z = b.w1z[e];
    const double w2x = b.w2x[e], w2y = b.w2y[e], w2z = b.w2z[e];
    const double spin = half_dt * (ox * (w1x + w2x) + oy * (w1y + w2y) + oz * (w1z + w2z));
    const double twx = spin * ox, twy = spin * oy, twz = spin * oz;
    const double ratchet = (r1 + r2) * inv_distance;
    const double cx = r2 * w2x + r1 * w1x, cy = r2 * w2y + r1 * w1y, cz = r2 * w2z + r1 * w1z;
    const double relx = ratchet * dvx - (cy * nz - cz * ny);
    const double rely = ratchet * dvy - (cz * nx - cx * nz);
    const double relz = ratchet * dvz - (cx * ny - cy * nx);
    const double rel_n = nx * relx + ny * rely + nz * relz;
    const double six = dt * (relx - rel_n * nx), siy = dt * (rely - rel_n * ny),
                 siz = dt * (relz - rel_n * nz);

    // contact_stiffness
    const double k1 = b.k1[e], k2 = b.k2[e];
    const double kn = k1 * k2 / (k1 + k2);  // eq. 3
    const double kt = p.stiffness_ratio[e] * kn;

    // evaluate_contact: F_N (eq. 2), F_T rotated with the contact plane,
    // incremented and held to the Coulomb limit (eq. 5)
    const double fn = kn * overlap;
    double ftx = b.ftx[e], fty = b.fty[e], ftz = b.ftz[e];
    {
      const double ax = fty * frz - ftz * fry, ay = ftz * frx - ftx * frz, az = ftx * fry - fty * frx;
      ftx -= ax, fty -= ay, ftz -= az;
      const double qx = fty * twz - ftz * twy, qy = ftz * twx - ftx * twz, qz = ftx * twy - fty * twx;
      ftx -= qx, fty -= qy, ftz -= qz;
    }
    ftx -= kt * six, fty -= kt * siy, ftz -= kt * siz;
    // before the increment, as evaluate_contact forms it for the dissipation
    const double old_x = ftx + kt * six, old_y = fty + kt * siy, old_z = ftz + kt * siz;
    const double ft_max = fn * p.tan_friction[e];
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const bool sliding = ft2 > ft_max * ft_max;
    const double slide_scale = ft_max / std::sqrt(ft2);
    const double ft_scale = sliding ? slide_scale : 1.0;
    ftx *= ft_scale, fty *= ft_scale, ftz *= ft_scale;
    b.ftx[e] = ftx, b.fty[e] = fty, b.ftz[e] = ftz;
    const double f1x = -fn * nx - ftx, f1y = -fn * ny - fty, f1z = -fn * nz - ftz;
    if constexpr (Energy) {
      // slip_dissipation(old, new, δΔ_T, K_T)
      const double work =
          -0.5 * ((old_x + ftx) * six + (old_y + fty) * siy + (old_z + ftz) * siz);
      const double rise = -0.5 * ((ftx * ftx + fty * fty + ftz * ftz) -
                                  (old_x * old_x + old_y * old_y + old_z * old_z)) / kt;
      const double loss = work + rise;
      const double sliding_loss = sliding ? loss : 0.0;
      b.friction_dissipation[e] = kt > 0.0 ? sliding_loss : 0.0;
      b.elastic_normal[e] = 0.5 * kn * overlap * overlap;
      const double held = 0.5 * (ftx * ftx + fty * fty + ftz * ftz) / kt;
      b.elastic_tangential[e] = kt > 0.0 ? held : 0.0;
    }

    double cpx = 0.0, cpy = 0.0, cpz = 0.0;  // couple on 2
    double rolling_loss = 0.0, rolling_held = 0.0;
    const double rrx = dt * (w2x - w1x), rry = dt * (w2y - w1y), rrz = dt * (w2z - w1z);
    const double rr_n = nx * rrx + ny * rry + nz * rrz;
    if constexpr (Rolling) {  // eq. 6–8
      const double mean_radius = 0.5 * (r1 + r2);
      const double product = r1 * r2, mean_square = mean_radius * mean_radius;
      const double lever2 = p.rolling_lever_yade[e] != 0.0 ? product : mean_square;
      const double kr = p.rolling_stiffness[e] * lever2 * kt;
      const double smaller = r1 < r2 ? r1 : r2;
      const double limit_lever = p.rolling_limit_yade[e] != 0.0 ? smaller : mean_radius;
      const double limit = p.rolling_limit[e] * limit_lever;
      const double rolling_limit = p.rolling_limit[e] >= 0.0 ? limit : -1.0;
      const double bendx = rrx - rr_n * nx, bendy = rry - rr_n * ny, bendz = rrz - rr_n * nz;
      double mx = b.mrx[e], my = b.mry[e], mz = b.mrz[e];
      {
        const double ax = my * frz - mz * fry, ay = mz * frx - mx * frz, az = mx * fry - my * frx;
        mx -= ax, my -= ay, mz -= az;
        const double qx = my * twz - mz * twy, qy = mz * twx - mx * twz, qz = mx * twy - my * twx;
        mx -= qx, my -= qy, mz -= qz;
      }
      const double mold_x = mx, mold_y = my, mold_z = mz;
      mx -= kr * bendx, my -= kr * bendy, mz -= kr * bendz;
      const double m_max = rolling_limit * fn;  // eq. 7
      const double m2 = mx * mx + my * my + mz * mz;
      const bool rolling_slip = rolling_limit >= 0.0 && m2 > m_max * m_max;
      const double roll_scale = m_max / std::sqrt(m2);
      const double m_scale = rolling_slip ? roll_scale : 1.0;
      mx *= m_scale, my *= m_scale, mz *= m_scale;
      const bool active = kr > 0.0;
      if constexpr (Energy) {
        const double work =
            -0.5 * ((mold_x + mx) * bendx + (mold_y + my) * bendy + (mold_z + mz) * bendz);
        const double rise =
            -0.5 * ((mx * mx + my * my + mz * mz) -
                    (mold_x * mold_x + mold_y * mold_y + mold_z * mold_z)) / kr;
        const double loss = work + rise;
        const double slip_loss = rolling_slip ? loss : 0.0;
        rolling_loss = active ? slip_loss : 0.0;
        const double held = 0.5 * (mx * mx + my * my + mz * mz) / kr;
        rolling_held = active ? held : 0.0;
      }
      b.mrx[e] = active ? mx : b.mrx[e];
      b.mry[e] = active ? my : b.mry[e];
      b.mrz[e] = active ? mz : b.mrz[e];
      cpx += active ? mx : 0.0, cpy += active ? my : 0.0, cpz += active ? mz : 0.0;
    }
    if constexpr (Twisting) {  // YADE's twisting spring about n
      const double ktw = p.twisting_stiffness[e] * r1 * r2 * kt;
      const double smaller = r1 < r2 ? r1 : r2;
      const double limit = p.twisting_limit[e] * smaller;
      const double twisting_limit = p.twisting_limit[e] >= 0.0 ? limit : -1.0;
      const double mt_old = b.mt[e];
      double mt = mt_old - ktw * rr_n;
      const double mt_max = twisting_limit * fn;
      const bool twist_slip = twisting_limit >= 0.0 && std::abs(mt) > mt_max;
      const double held_limit = std::copysign(mt_max, mt);
      mt = twist_slip ? held_limit : mt;
      const bool active = ktw > 0.0;
      if constexpr (Energy) {
        const double loss = -0.5 * (mt_old + mt) * rr_n - 0.5 * (mt * mt - mt_old * mt_old) / ktw;
        const double slip_loss = twist_slip ? loss : 0.0;
        rolling_loss += active ? slip_loss : 0.0;
        const double held = 0.5 * mt * mt / ktw;
        rolling_held += active ? held : 0.0;
      }
      b.mt[e] = active ? mt : mt_old;
      const double tx = mt * nx, ty = mt * ny, tz = mt * nz;
      cpx += active ? tx : 0.0, cpy += active ? ty : 0.0, cpz += active ? tz : 0.0;
    }
    if constexpr (Energy) {
      b.rolling_dissipation[e] = rolling_loss;
      b.elastic_rolling[e] = rolling_held;
    }

    // lever arms to the contact point in the middle of the overlap
    const double arm1 = r1 - 0.5 * overlap, arm2 = r2 - 0.5 * overlap;
    const double ncx = ny * f1z - nz * f1y, ncy = nz * f1x - nx * f1z, ncz = nx * f1y - ny * f1x;
    b.f1x[e] = f1x, b.f1y[e] = f1y, b.f1z[e] = f1z;
    b.t1x[e] = arm1 * ncx - cpx, b.t1y[e] = arm1 * ncy - cpy, b.t1z[e] = arm1 * ncz - cpz;
    b.t2x[e] = arm2 * ncx + cpx, b.t2y[e] = arm2 * ncy + cpy, b.t2z[e] = arm2 * ncz + cpz;
  }
}

/// compute<Rolling, Twisting, Energy> for the variant 4 Rolling + 2 Twisting
/// + Energy, as the pair kernel runs it (simulation.cpp: compiled for the
/// processor's best x86-64 level); tests/dem/test_contact_law_lanes.cpp
/// holds it to the scalar pieces of contact_law.hpp.
void compute_block(PairBlock& block, const PairParameters& parameters, double dt, int variant);

}  // namespace fdcosim::dem::lanes
