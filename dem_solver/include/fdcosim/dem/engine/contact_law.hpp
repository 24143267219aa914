// The contact law of the paper (eq. 1–8), one small piece that every contact
// calls: sphere–sphere, sphere–plane and sphere–triangle (face, edge, vertex).
// A caller describes the contact by its kinematics (normal, overlap, relative
// motion over the step), gives the pair's stiffnesses and the contact's
// history, and gets the force on body 1 and the couple on body 2 back; it
// then applies them with the lever arms of its own geometry.
//
// Conventions (those of YADE's ScGeom / Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
// so that results compare with YADE 2023.02a):
//   - the unit normal n points from body 1 to body 2; for a sphere against a
//     boundary, body 1 is the boundary and body 2 the sphere;
//   - F_N = K_N Δ ≥ 0 (eq. 2), force on body 1 = −F_N n − F_T, on body 2 the
//     opposite;
//   - F_T is incremental (eq. 2): rotated with the contact frame, then
//     F_T ← F_T − K_T δΔ_T, and scaled back to F_N tan μ when larger (eq. 5);
//   - M_r (eq. 6–7) is incremental too: rotated, M_r ← M_r − K_r δθ_r with the
//     bending part of the relative rotation, scaled back to M_lim; couple on
//     body 2 = +M_r, on body 1 = −M_r.
#pragma once

#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/material.hpp>

#include <algorithm>
#include <cmath>

/// The contact pieces below are small and run once per contact per step:
/// they must be inlined into the loops that call them.
#if defined(__GNUC__)
#define FDCOSIM_DEM_INLINE inline __attribute__((always_inline))
#else
#define FDCOSIM_DEM_INLINE inline
#endif

namespace fdcosim::dem {

/// The stiffnesses and limits of one contact, formed once per step from the
/// pair's materials and radii.
struct ContactStiffness {
  double normal = 0.0;          ///< K_N (eq. 3–4)
  double tangential = 0.0;      ///< K_T = α K_N
  double tan_friction = 0.0;    ///< tan μ (eq. 5)
  double rolling = 0.0;         ///< K_r (eq. 8); 0: no rolling resistance
  double rolling_limit = -1.0;  ///< M_lim / F_N (eq. 7); < 0: unlimited
  double twisting = 0.0;        ///< K_tw (YADE); 0: no twisting moment
  double twisting_limit = -1.0; ///< M_tw,lim / F_N; < 0: unlimited
};

/// What happened at one contact over the step.
struct ContactKinematics {
  Vec3 normal;                ///< unit, from body 1 to body 2
  double overlap = 0.0;       ///< Δ = r1 + r2 − d0 > 0 (eq. 1)
  Vec3 shear_increment;       ///< δΔ_T: tangential displacement of 2 relative to 1 over the step
  Vec3 frame_rotation;        ///< n_old × n: tilt of the contact plane over the step
  Vec3 twist_rotation;        ///< ½ dt ((ω1 + ω2)·n_old) n_old: spin of the plane about n
  Vec3 relative_rotation;     ///< (ω2 − ω1) dt
};

struct ContactResponse {
  Vec3 force_on_1;                   ///< −F_N n − F_T
  Vec3 couple_on_2 = Vec3::Zero();   ///< M_r + M_tw n (body 1 gets the opposite)
  double normal_force = 0.0;         ///< F_N
  double friction_dissipation = 0.0; ///< energy lost by Coulomb sliding this step, J
  double rolling_dissipation = 0.0;  ///< energy lost by rolling (and twisting) slip, J
};

/// K_i = 2 E_i r_i (eq. 4).
inline double particle_normal_stiffness(double young_modulus, double radius) {
  return 2.0 * young_modulus * radius;
}

/// K_N = K1 K2 / (K1 + K2) (eq. 3).
inline double series_stiffness(double k1, double k2) { return k1 * k2 / (k1 + k2); }

/// The law's formulas on plain values, written once and used by both
/// callers: the Eigen pieces below (walls, triangle surfaces, the separation
/// bookkeeping) and the pair kernel's lanes (pair_lanes.hpp), which call them
/// once per lane inside a SIMD loop. Every function is inline and takes and
/// returns small structs of doubles, which the compiler keeps in registers.
///
/// `BranchFree` only chooses how a conditional part is computed, never what:
/// true (the lanes) evaluates both sides and selects, so every lane runs the
/// same vector instructions; false (one contact at a time) skips the side
/// not taken, so a wall contact that sticks pays no square root for the
/// Coulomb scaling. A side's formula is one lambda, evaluated in both forms.
namespace law {

struct V3 {
  double x, y, z;
};
FDCOSIM_DEM_INLINE V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
FDCOSIM_DEM_INLINE V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
FDCOSIM_DEM_INLINE V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
FDCOSIM_DEM_INLINE double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
FDCOSIM_DEM_INLINE V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
FDCOSIM_DEM_INLINE V3 select(bool condition, V3 a, V3 b) {
  return {condition ? a.x : b.x, condition ? a.y : b.y, condition ? a.z : b.z};
}
FDCOSIM_DEM_INLINE V3 of(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
FDCOSIM_DEM_INLINE Vec3 of(V3 v) { return Vec3(v.x, v.y, v.z); }

FDCOSIM_DEM_INLINE double select(bool condition, double a, double b) { return condition ? a : b; }

/// `condition ? value() : otherwise`, in the form BranchFree asks for. The
/// branch-free form selects field by field (select(): a ternary on a whole
/// struct would be a branch, and the lanes' loop would not vectorise).
template <bool BranchFree, class Value, class T>
FDCOSIM_DEM_INLINE T when(bool condition, Value&& value, T otherwise) {
  if constexpr (BranchFree) {
    return select(condition, T(value()), otherwise);
  } else {
    return condition ? T(value()) : otherwise;
  }
}

/// A moment spring's new value and the energy its slip dissipated.
struct SpringUpdate {
  V3 moment;
  double dissipation;
};
FDCOSIM_DEM_INLINE SpringUpdate select(bool condition, const SpringUpdate& a, const SpringUpdate& b) {
  return {select(condition, a.moment, b.moment), select(condition, a.dissipation, b.dissipation)};
}
struct TwistUpdate {
  double moment, dissipation;
};
FDCOSIM_DEM_INLINE TwistUpdate select(bool condition, const TwistUpdate& a, const TwistUpdate& b) {
  return {select(condition, a.moment, b.moment), select(condition, a.dissipation, b.dissipation)};
}

/// ContactKinematics on plain values.
struct Kinematics {
  V3 normal;
  double overlap;
  V3 shear_increment, frame_rotation, twist_rotation, relative_rotation;
};

/// ContactHistory on plain values.
struct History {
  V3 shear_force, rolling_moment;
  double twisting_moment;
};

/// ContactResponse on plain values.
struct Response {
  V3 force_on_1, couple_on_2;
  double normal_force, friction_dissipation, rolling_dissipation;
};

/// Kinematics of two touching spheres (YADE's Ig2_Sphere_Sphere_ScGeom with
/// avoidGranularRatcheting and ScGeom::precompute). `branch` = x2 − x1 at
/// this step, `distance` = |branch| < r1 + r2; `dv` = v2 − v1, the leapfrog
/// half-step velocities that moved the spheres to x1, x2, so the previous
/// branch is branch − dt dv and no previous normal needs to be stored.
FDCOSIM_DEM_INLINE Kinematics sphere_sphere_kinematics(V3 branch, double distance, double r1, double r2, V3 dv,
                                                       V3 w1, V3 w2, double dt) {
  Kinematics k;
  const double inv_distance = 1.0 / distance;
  k.normal = inv_distance * branch;
  k.overlap = r1 + r2 - distance;  // eq. 1
  // the old branch divided by the new distance: |old| = |new| (1 + O(dt v/d)),
  // and the rotation it gives is itself O(dt v/d), so the difference is of
  // second order and one square root per contact is saved
  const V3 old_normal = inv_distance * (branch - dt * dv);
  k.frame_rotation = cross(old_normal, k.normal);
  k.twist_rotation = (0.5 * dt * dot(old_normal, w1 + w2)) * old_normal;
  // relative velocity at the contact, centre term scaled by (r1+r2)/d so that a
  // closed elastic cycle leaves no shear (McNamara, as YADE)
  const double ratchet = (r1 + r2) * inv_distance;
  // (r2 w2 formed first, as a statement of its own: the order in which the
  // compiler meets the two products decides which one a fused multiply-add
  // absorbs, and the operands of an operator call have no order)
  const V3 spin_2 = r2 * w2;
  const V3 spin_sum = spin_2 + r1 * w1;
  const V3 relative = ratchet * dv - cross(spin_sum, k.normal);
  k.shear_increment = dt * (relative - dot(k.normal, relative) * k.normal);
  k.relative_rotation = dt * (w2 - w1);
  return k;
}

/// The pair's properties that the stiffnesses depend on, as numbers:
/// PairProperties with the switches folded in (0 stiffness: no rolling or
/// twisting resistance; a negative limit: unlimited).
struct PairValues {
  double stiffness_ratio;    ///< α = K_T / K_N
  double tan_friction;       ///< tan μ (eq. 5)
  double rolling_stiffness;  ///< β_r; 0: no rolling resistance
  bool rolling_lever_yade;   ///< r1 r2 (YADE), else ((r1+r2)/2)² (eq. 8)
  double rolling_limit;      ///< η_r; < 0: unlimited
  bool rolling_limit_yade;   ///< min(r1, r2) (YADE), else (r1+r2)/2 (eq. 7)
  double twisting_stiffness; ///< α_tw; 0: no twisting moment
  double twisting_limit;     ///< η_tw; < 0: unlimited
};

FDCOSIM_DEM_INLINE PairValues pair_values(const PairProperties& pair, double tan_friction) {
  return {pair.stiffness_ratio,
          tan_friction,
          pair.rolling ? pair.rolling_stiffness : 0.0,
          pair.rolling_stiffness_form == RollingStiffness::yade,
          pair.rolling ? pair.rolling_limit : -1.0,
          pair.rolling_limit_form == RollingLimit::yade,
          pair.twisting ? pair.twisting_stiffness : 0.0,
          pair.twisting ? pair.twisting_limit : -1.0};
}

/// Stiffnesses of a contact of normal stiffness K_N between sides of
/// (equivalent) radii r1, r2: K_T = α K_N (eq. 2), K_r = β_r lever² K_T
/// (eq. 8, or YADE's r1 r2), M_lim / F_N = η_r lever (eq. 7, or YADE's
/// min(r1, r2)), and YADE's twisting spring K_tw = α_tw r1 r2 K_T.
FDCOSIM_DEM_INLINE ContactStiffness stiffness(const PairValues& p, double normal_stiffness, double r1, double r2) {
  ContactStiffness s;
  s.normal = normal_stiffness;
  s.tangential = p.stiffness_ratio * s.normal;
  s.tan_friction = p.tan_friction;
  const double mean_radius = 0.5 * (r1 + r2);
  const double smaller = r1 < r2 ? r1 : r2;
  const double lever2 = p.rolling_lever_yade ? r1 * r2 : mean_radius * mean_radius;
  s.rolling = p.rolling_stiffness * lever2 * s.tangential;
  const double limit = p.rolling_limit * (p.rolling_limit_yade ? smaller : mean_radius);
  s.rolling_limit = p.rolling_limit >= 0.0 ? limit : -1.0;
  s.twisting = p.twisting_stiffness * r1 * r2 * s.tangential;
  const double twisting_limit = p.twisting_limit * smaller;
  s.twisting_limit = p.twisting_limit >= 0.0 ? twisting_limit : -1.0;
  return s;
}

/// Rotates a vector attached to the contact plane with the plane (YADE's
/// ScGeom::rotate, first order in the rotation).
FDCOSIM_DEM_INLINE V3 rotate_with_contact(V3 v, const Kinematics& k) {
  v = v - cross(v, k.frame_rotation);
  return v - cross(v, k.twist_rotation);
}

/// Energy lost in one step by a spring that slipped: the work the bodies did
/// on it over the increment, −(F_old + F_new)/2 · δ (the pairing of forces
/// and displacements that leapfrog's kinetic energy obeys), less the rise of
/// its elastic energy (|F_new|² − |F_old|²)/(2K). For steady sliding this is
/// YADE's plastic slip × limit force; when the limit drops because F_N does
/// (no slip increment) it is the elastic energy released, which YADE's
/// formula misses, so the balance of energy.hpp closes.
FDCOSIM_DEM_INLINE double slip_dissipation(V3 old_force, V3 new_force, V3 increment, double stiffness) {
  return -0.5 * dot(old_force + new_force, increment) -
         0.5 * (dot(new_force, new_force) - dot(old_force, old_force)) / stiffness;
}
FDCOSIM_DEM_INLINE double slip_dissipation(double old_moment, double new_moment, double increment,
                                           double stiffness) {
  return -0.5 * (old_moment + new_moment) * increment -
         0.5 * (new_moment * new_moment - old_moment * old_moment) / stiffness;
}

/// The contact law, eq. 2–8, and the energy its slips dissipate.
/// Rolling / Twisting = false compile the moment parts out (a scene without
/// rolling resistance pays nothing for them); a contact with zero rolling
/// or twisting stiffness leaves that part of its history untouched.
template <bool Rolling, bool Twisting, bool BranchFree>
FDCOSIM_DEM_INLINE Response evaluate(const Kinematics& k, const ContactStiffness& s, History& history) {
  // (locals, not a Response filled in place: a struct written member by
  // member is a block copy that stops the lanes' loop from vectorising)
  const double fn = s.normal * k.overlap;  // eq. 2

  // F_T rotated with the contact plane, incremented (eq. 2) and held to the
  // Coulomb limit (eq. 5)
  const V3 ft_rotated = rotate_with_contact(history.shear_force, k);
  V3 ft = ft_rotated - s.tangential * k.shear_increment;
  const V3 ft_old = ft + s.tangential * k.shear_increment;  // as the slip's work pairs it
  const double ft_max = fn * s.tan_friction;
  const double ft2 = dot(ft, ft);
  const bool sliding = ft2 > ft_max * ft_max;
  ft = when<BranchFree>(sliding, [&] { return (ft_max / std::sqrt(ft2)) * ft; }, ft);
  const double friction_dissipation =
      when<BranchFree>(sliding & (s.tangential > 0.0),
                       [&] { return slip_dissipation(ft_old, ft, k.shear_increment, s.tangential); }, 0.0);
  history.shear_force = ft;
  V3 couple_on_2{0.0, 0.0, 0.0};
  double rolling_dissipation = 0.0;

  if constexpr (Rolling) {  // eq. 6–7, incremental θ_r = Σ dθ_r
    const auto roll = [&]() -> SpringUpdate {
      const V3 bend = k.relative_rotation - dot(k.normal, k.relative_rotation) * k.normal;
      const V3 m_old = rotate_with_contact(history.rolling_moment, k);
      V3 m = m_old - s.rolling * bend;
      const double m_max = s.rolling_limit * fn;  // eq. 7
      const double m2 = dot(m, m);
      const bool slip = s.rolling_limit >= 0.0 && m2 > m_max * m_max;
      m = when<BranchFree>(slip, [&] { return (m_max / std::sqrt(m2)) * m; }, m);
      return {m, when<BranchFree>(slip, [&] { return slip_dissipation(m_old, m, bend, s.rolling); }, 0.0)};
    };
    const bool active = s.rolling > 0.0;
    const SpringUpdate r = when<BranchFree>(active, roll, SpringUpdate{history.rolling_moment, 0.0});
    history.rolling_moment = r.moment;
    rolling_dissipation += r.dissipation;
    couple_on_2 = couple_on_2 + select(active, r.moment, V3{0.0, 0.0, 0.0});
  }
  if constexpr (Twisting) {  // YADE's twisting spring about n
    const auto twist = [&]() -> TwistUpdate {
      const double angle = dot(k.normal, k.relative_rotation);
      const double mt_old = history.twisting_moment;
      double mt = mt_old - s.twisting * angle;
      const double mt_max = s.twisting_limit * fn;
      const bool slip = s.twisting_limit >= 0.0 && std::abs(mt) > mt_max;
      mt = slip ? std::copysign(mt_max, mt) : mt;
      return {mt, when<BranchFree>(slip, [&] { return slip_dissipation(mt_old, mt, angle, s.twisting); }, 0.0)};
    };
    const bool active = s.twisting > 0.0;
    const TwistUpdate t = when<BranchFree>(active, twist, TwistUpdate{history.twisting_moment, 0.0});
    history.twisting_moment = t.moment;
    rolling_dissipation += t.dissipation;
    couple_on_2 = couple_on_2 + select(active, t.moment * k.normal, V3{0.0, 0.0, 0.0});
  }
  return {-fn * k.normal - ft, couple_on_2, fn, friction_dissipation, rolling_dissipation};
}

/// Elastic energy stored in a contact: ½F_N²/K_N, ½|F_T|²/K_T, ½|M_r|²/K_r,
/// ½M_tw²/K_tw (0 for a spring of zero stiffness).
struct ElasticEnergy {
  double normal, tangential, rolling, twisting;
};
FDCOSIM_DEM_INLINE ElasticEnergy elastic_energy(const ContactStiffness& s, double overlap, const History& h) {
  const double tangential = 0.5 * dot(h.shear_force, h.shear_force) / s.tangential;
  const double rolling = 0.5 * dot(h.rolling_moment, h.rolling_moment) / s.rolling;
  const double twisting = 0.5 * h.twisting_moment * h.twisting_moment / s.twisting;
  return {0.5 * s.normal * overlap * overlap, s.tangential > 0.0 ? tangential : 0.0,
          s.rolling > 0.0 ? rolling : 0.0, s.twisting > 0.0 ? twisting : 0.0};
}

}  // namespace law

/// Stiffnesses of a contact of normal stiffness K_N between sides of
/// (equivalent) radii r1, r2, with the pair's properties (law::stiffness).
/// `tan_friction` = tan(pair.friction_angle), passed in by hot loops that
/// cache it per material pair.
FDCOSIM_DEM_INLINE ContactStiffness contact_stiffness(const PairProperties& pair, double normal_stiffness,
                                          double r1, double r2, double tan_friction) {
  return law::stiffness(law::pair_values(pair, tan_friction), normal_stiffness, r1, r2);
}
inline ContactStiffness contact_stiffness(const PairProperties& pair, double normal_stiffness,
                                          double r1, double r2) {
  return contact_stiffness(pair, normal_stiffness, r1, r2, std::tan(pair.friction_angle));
}

/// Sphere–sphere stiffnesses (eq. 3–4, 8).
inline ContactStiffness sphere_sphere_stiffness(const PairProperties& pair, double young1,
                                                double r1, double young2, double r2) {
  const double kn = series_stiffness(particle_normal_stiffness(young1, r1),
                                     particle_normal_stiffness(young2, r2));
  return contact_stiffness(pair, kn, r1, r2);
}

/// The boundary's equivalent radius for a sphere of radius r (WallStiffness);
/// a rigid boundary's rolling lever is the sphere's own radius.
inline double boundary_equivalent_radius(WallStiffness form, double sphere_radius) {
  return form == WallStiffness::yade_facet ? 2.0 * sphere_radius : sphere_radius;
}

/// Sphere–boundary stiffnesses, K_N per the pair's WallStiffness (rigid: the
/// particle's own 2 E r, paper §2.3 "equal to that of the discrete particles").
inline ContactStiffness sphere_boundary_stiffness(const PairProperties& pair,
                                                  double sphere_young, double sphere_radius,
                                                  double boundary_young, double tan_friction) {
  const double k_sphere = particle_normal_stiffness(sphere_young, sphere_radius);
  const double r_boundary = boundary_equivalent_radius(pair.wall_stiffness, sphere_radius);
  const double kn =
      pair.wall_stiffness == WallStiffness::rigid
          ? k_sphere
          : series_stiffness(particle_normal_stiffness(boundary_young, r_boundary), k_sphere);
  return contact_stiffness(pair, kn, r_boundary, sphere_radius, tan_friction);
}
inline ContactStiffness sphere_boundary_stiffness(const PairProperties& pair,
                                                  double sphere_young, double sphere_radius,
                                                  double boundary_young) {
  return sphere_boundary_stiffness(pair, sphere_young, sphere_radius, boundary_young,
                                   std::tan(pair.friction_angle));
}

/// law::sphere_sphere_kinematics for the Eigen callers, with the two
/// spheres' half-step velocities v1, v2.
FDCOSIM_DEM_INLINE ContactKinematics sphere_sphere_kinematics(const Vec3& branch, double distance, double r1,
                                                              double r2, const Vec3& v1, const Vec3& v2,
                                                              const Vec3& w1, const Vec3& w2, double dt) {
  const law::Kinematics k = law::sphere_sphere_kinematics(law::of(branch), distance, r1, r2, law::of(Vec3(v2 - v1)),
                                                          law::of(w1), law::of(w2), dt);
  ContactKinematics out;
  out.normal = law::of(k.normal);
  out.overlap = k.overlap;
  out.shear_increment = law::of(k.shear_increment);
  out.frame_rotation = law::of(k.frame_rotation);
  out.twist_rotation = law::of(k.twist_rotation);
  out.relative_rotation = law::of(k.relative_rotation);
  return out;
}

/// Kinematics of a sphere (body 2) against a boundary (body 1). `normal`
/// points from the boundary to the sphere centre, `previous_normal` is the
/// contact's normal one step earlier (equal to `normal` for a fixed plane or
/// on the first step of a contact), `boundary_velocity` is the velocity of
/// the boundary's material point at the contact. The sphere's lever arm is
/// r − Δ/2 (contact point in the middle of the overlap, YADE's Ig2_Box_Sphere).
FDCOSIM_DEM_INLINE ContactKinematics sphere_boundary_kinematics(const Vec3& normal,
                                                    const Vec3& previous_normal, double overlap,
                                                    double sphere_radius,
                                                    const Vec3& sphere_velocity,
                                                    const Vec3& sphere_angular_velocity,
                                                    const Vec3& boundary_velocity,
                                                    const Vec3& boundary_angular_velocity,
                                                    double dt) {
  ContactKinematics k;
  k.normal = normal;
  k.overlap = overlap;
  k.frame_rotation = previous_normal.cross(normal);
  k.twist_rotation =
      (0.5 * dt * previous_normal.dot(boundary_angular_velocity + sphere_angular_velocity)) *
      previous_normal;
  const Vec3 arm = -(sphere_radius - 0.5 * overlap) * normal;  // centre -> contact point
  const Vec3 relative = sphere_velocity + sphere_angular_velocity.cross(arm) - boundary_velocity;
  k.shear_increment = dt * (relative - normal.dot(relative) * normal);
  k.relative_rotation = dt * (sphere_angular_velocity - boundary_angular_velocity);
  return k;
}

namespace law {
FDCOSIM_DEM_INLINE Kinematics of(const ContactKinematics& k) {
  return {of(k.normal), k.overlap, of(k.shear_increment), of(k.frame_rotation), of(k.twist_rotation),
          of(k.relative_rotation)};
}
FDCOSIM_DEM_INLINE History of(const ContactHistory& h) {
  return {of(h.shear_force), of(h.rolling_moment), h.twisting_moment};
}
}  // namespace law

/// Rotates a vector attached to the contact plane with the plane (law::rotate_with_contact).
FDCOSIM_DEM_INLINE void rotate_with_contact(Vec3& v, const ContactKinematics& k) {
  v = law::of(law::rotate_with_contact(law::of(v), law::of(k)));
}

/// The contact law, eq. 2–8 (law::evaluate), one contact at a time.
template <bool Rolling, bool Twisting>
FDCOSIM_DEM_INLINE ContactResponse evaluate_contact(const ContactKinematics& k, const ContactStiffness& s,
                                                    ContactHistory& history) {
  law::History h = law::of(history);
  const law::Response r = law::evaluate<Rolling, Twisting, false>(law::of(k), s, h);
  history.shear_force = law::of(h.shear_force);
  if constexpr (Rolling) history.rolling_moment = law::of(h.rolling_moment);
  if constexpr (Twisting) history.twisting_moment = h.twisting_moment;
  ContactResponse out;
  out.force_on_1 = law::of(r.force_on_1);
  out.couple_on_2 = law::of(r.couple_on_2);
  out.normal_force = r.normal_force;
  out.friction_dissipation = r.friction_dissipation;
  out.rolling_dissipation = r.rolling_dissipation;
  return out;
}

/// Energy lost when a contact with history separates (F_N has dropped to
/// zero and with it the Coulomb and rolling limits, so the springs' energy is
/// released by slip): the stored tangential and rolling energy plus the work
/// of the last forces over the half step that leapfrog pairs with them,
/// −F/2 · δ (law::slip_dissipation with a new force of zero). `k` is
/// evaluated for the separated pair (overlap ≤ 0). Used only for the energy
/// bookkeeping.
inline ContactResponse release_on_separation(const ContactKinematics& k, const ContactStiffness& s,
                                             const ContactHistory& history) {
  const law::Kinematics lk = law::of(k);
  const law::V3 zero{0.0, 0.0, 0.0};
  ContactResponse out;
  out.force_on_1.setZero();
  if (s.tangential > 0.0)
    out.friction_dissipation =
        law::slip_dissipation(law::of(history.shear_force), zero, lk.shear_increment, s.tangential);
  if (s.rolling > 0.0) {
    const law::V3 bend = lk.relative_rotation - law::dot(lk.normal, lk.relative_rotation) * lk.normal;
    out.rolling_dissipation = law::slip_dissipation(law::of(history.rolling_moment), zero, bend, s.rolling);
  }
  if (s.twisting > 0.0)
    out.rolling_dissipation += law::slip_dissipation(history.twisting_moment, 0.0,
                                                     law::dot(lk.normal, lk.relative_rotation), s.twisting);
  return out;
}

/// Elastic energy stored in a contact (law::elastic_energy).
using ContactElasticEnergy = law::ElasticEnergy;
inline ContactElasticEnergy contact_elastic_energy(const ContactStiffness& s, double overlap,
                                                   const ContactHistory& h) {
  return law::elastic_energy(s, overlap, law::of(h));
}

}  // namespace fdcosim::dem
