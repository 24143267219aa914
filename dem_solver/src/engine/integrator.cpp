#include <fdcosim/dem/engine/integrator.hpp>
#include <fdcosim/dem/engine/material.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdcosim::dem {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

inline double sign(double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); }

// YADE's cundallDamp2nd: each component of the acceleration is reduced by the
// factor λ when it accelerates the motion (sign taken with the mid-step
// velocity estimate v + a dt/2), increased by λ when it decelerates it.
inline Vec3 damped(const Vec3& a, const Vec3& v, double dt, double lambda) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = a[k] * (1.0 - lambda * sign(a[k] * (v[k] + 0.5 * dt * a[k])));
  return out;
}

template <bool Energy, bool Displacement>
IntegrationExtremes integrate_range(ParticleStore& p, std::size_t begin, std::size_t end, double dt,
                       const IntegratorSettings& settings, EnergyLedger* energy,
                       const Vec3* reference_position) {
  const double lambda = settings.local_damping;
  const Vec3 g = settings.gravity;
  double damping_loss = 0.0, gravity_work = 0.0, kinetic_t = 0.0, kinetic_r = 0.0;
  double max_displacement2 = 0.0, max_speed2 = 0.0;
  // the arrays once, outside the loop (the stores to them could otherwise
  // make the compiler reload their addresses for every particle)
  const double* inverse_mass = p.inverse_mass.data();
  const double* inverse_inertia = p.inverse_inertia.data();
  const Vec3* force = p.force.data();
  const Vec3* torque = p.torque.data();
  Vec3* position = p.position.data();
  Vec3* velocity = p.velocity.data();
  Vec3* angular_velocity = p.angular_velocity.data();
  for (std::size_t i = begin; i < end; ++i) {
    const double inv_m = inverse_mass[i];
    Vec3 v = velocity[i];
    if (inv_m > 0.0) {
      const Vec3 a = force[i] * inv_m + g;
      const Vec3 a_damped = damped(a, v, dt, lambda);
      const Vec3 v_new = v + dt * a_damped;
      if constexpr (Energy) {
        const double m = 1.0 / inv_m;
        const Vec3 v_mid = 0.5 * (v + v_new);
        damping_loss -= m * dt * (a_damped - a).dot(v_mid);
        gravity_work += m * dt * g.dot(v_mid);
        kinetic_t += 0.5 * m * v_new.squaredNorm();
      }
      v = v_new;
      velocity[i] = v;
      max_speed2 = std::max(max_speed2, v.squaredNorm());
    }
    // the new position from registers, not read back after its store
    const Vec3 x_new = position[i] + dt * v;
    position[i] = x_new;
    if constexpr (Displacement) {
      // A non-finite position (a NaN or Inf force or velocity) counts as an
      // infinite displacement: std::max would drop a NaN, and the step must
      // stop on it (Simulation::finish_step names the grain).
      const double d2 = (x_new - reference_position[i]).squaredNorm();
      max_displacement2 = std::max(max_displacement2, d2 < kInfinity ? d2 : kInfinity);
    }

    const double inv_i = inverse_inertia[i];
    if (inv_i > 0.0) {
      const Vec3 w = angular_velocity[i];
      const Vec3 alpha = torque[i] * inv_i;
      const Vec3 alpha_damped = damped(alpha, w, dt, lambda);
      const Vec3 w_new = w + dt * alpha_damped;
      if constexpr (Energy) {
        const double inertia = 1.0 / inv_i;
        damping_loss -= inertia * dt * (alpha_damped - alpha).dot(0.5 * (w + w_new));
        kinetic_r += 0.5 * inertia * w_new.squaredNorm();
      }
      angular_velocity[i] = w_new;
    }
  }
  if constexpr (Energy) {
    energy->damping_dissipated += damping_loss;
    energy->gravity_work += gravity_work;
    energy->kinetic_translational += kinetic_t;
    energy->kinetic_rotational += kinetic_r;
  }
  return {max_displacement2, max_speed2};
}

}  // namespace

IntegrationExtremes integrate_leapfrog(ParticleStore& particles, std::size_t begin, std::size_t end, double dt,
                          const IntegratorSettings& settings, EnergyLedger* energy,
                          const Vec3* reference_position) {
  const Vec3* ref = reference_position;
  if (energy != nullptr)
    return ref != nullptr ? integrate_range<true, true>(particles, begin, end, dt, settings, energy, ref)
                          : integrate_range<true, false>(particles, begin, end, dt, settings, energy, ref);
  return ref != nullptr ? integrate_range<false, true>(particles, begin, end, dt, settings, nullptr, ref)
                        : integrate_range<false, false>(particles, begin, end, dt, settings, nullptr, ref);
}

double p_wave_timestep(const ParticleStore& particles, const MaterialTable& materials) {
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Material& m = materials.material(particles.material[i]);
    dt = std::min(dt, particles.radius[i] / std::sqrt(m.young_modulus / m.density));
  }
  return dt;
}

double contact_timestep(const ParticleStore& particles, const MaterialTable& materials) {
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.inverse_mass[i] <= 0.0) continue;
    const Material& m = materials.material(particles.material[i]);
    const double k = 2.0 * m.young_modulus * particles.radius[i];  // eq. 4
    dt = std::min(dt, std::sqrt(particles.mass(i) / k));
  }
  return dt;
}

}  // namespace fdcosim::dem
