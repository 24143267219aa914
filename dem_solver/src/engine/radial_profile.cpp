#include "fdcosim/dem/engine/radial_profile.hpp"

#include "fdcosim/dem/engine/stress_measure.hpp"

#include <cmath>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

constexpr double pi = 3.14159265358979323846;

// Points filling the unit ball evenly: the cells of a 10 × 10 × 10 lattice
// whose centres fall inside it (552 of them), each carrying the same volume.
const std::vector<Vec3>& unit_ball_points() {
  static const std::vector<Vec3> points = [] {
    std::vector<Vec3> p;
    constexpr int n = 10;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Vec3 x(-1.0 + (2 * i + 1.0) / n, -1.0 + (2 * j + 1.0) / n, -1.0 + (2 * k + 1.0) / n);
          if (x.squaredNorm() <= 1.0) p.push_back(x);
        }
    return p;
  }();
  return points;
}

}  // namespace

std::vector<RadialBin> radial_profile(const Simulation& simulation, double axis_y, double axis_z,
                                      double inner, double outer, double width, double x_min, double x_max) {
  if (!(width > 0.0) || !(outer > inner) || !(inner >= 0.0) || !(x_max > x_min)) {
    throw std::invalid_argument("radial_profile: needs 0 <= inner < outer, width > 0 and x_min < x_max");
  }
  const std::size_t n_bins = std::size_t(std::ceil((outer - inner) / width - 1e-9));
  std::vector<RadialBin> bins(n_bins);
  for (std::size_t b = 0; b < n_bins; ++b) {
    bins[b].inner = inner + b * width;
    bins[b].outer = std::min(outer, inner + (b + 1) * width);
  }
  auto bin_of = [&](double y, double z, double x) -> long {
    if (x < x_min || x >= x_max) return -1;
    const double r = std::hypot(y - axis_y, z - axis_z);
    if (r < inner || r >= outer) return -1;
    return std::min<long>(long((r - inner) / width), long(n_bins) - 1);
  };

  const ParticleStore& p = simulation.particles();
  const std::vector<Vec3>& ball = unit_ball_points();
  std::vector<double> solid(n_bins, 0.0), diameter_sum(n_bins, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const Vec3& c = p.position[i];
    // Only spheres that can reach the bins' span.
    const double across = std::hypot(c.y() - axis_y, c.z() - axis_z);
    if (across + r < inner || across - r >= outer || c.x() + r < x_min || c.x() - r >= x_max) continue;
    const double share = 4.0 / 3.0 * pi * r * r * r / double(ball.size());
    for (const Vec3& u : ball) {
      const Vec3 x = c + r * u;
      if (const long b = bin_of(x.y(), x.z(), x.x()); b >= 0) solid[b] += share;
    }
    if (const long b = bin_of(c.y(), c.z(), c.x()); b >= 0) {
      ++bins[b].grains;
      diameter_sum[b] += 2.0 * r;
    }
  }

  std::vector<Eigen::Matrix3d> cylindrical(n_bins, Eigen::Matrix3d::Zero());
  std::vector<AverageStressAccumulator> cartesian(n_bins);
  simulation.for_each_pair_contact([&](const PairContact& contact) {
    const Vec3& x1 = p.position[contact.slot1];
    const Vec3 point = x1 + contact.normal * (p.radius[contact.slot1] - 0.5 * contact.overlap);
    const long b = bin_of(point.y(), point.z(), point.x());
    if (b < 0) return;
    const double distance = p.radius[contact.slot1] + p.radius[contact.slot2] - contact.overlap;
    const Vec3 force = contact.normal_force * contact.normal + contact.shear_force;
    const Vec3 branch = distance * contact.normal;
    cartesian[b].add_contact(force, branch);
    // The same term in the frame (e_r, e_θ, e_x) of the contact point.
    const Eigen::Vector2d radial = Eigen::Vector2d(point.y() - axis_y, point.z() - axis_z).normalized();
    const Vec3 e_r(0.0, radial.x(), radial.y()), e_t(0.0, -radial.y(), radial.x());
    cylindrical[b](0, 0) += force.dot(e_r) * branch.dot(e_r);
    cylindrical[b](1, 1) += force.dot(e_t) * branch.dot(e_t);
  });

  for (std::size_t b = 0; b < n_bins; ++b) {
    RadialBin& bin = bins[b];
    const double volume = pi * (bin.outer * bin.outer - bin.inner * bin.inner) * (x_max - x_min);
    bin.porosity = 1.0 - solid[b] / volume;
    bin.mean_diameter = bin.grains > 0 ? diameter_sum[b] / double(bin.grains) : 0.0;
    const Eigen::Matrix3d stress = cartesian[b].stress(volume);
    bin.vertical_stress = stress(2, 2);
    bin.mean_stress = stress.trace() / 3.0;
    bin.radial_stress = cylindrical[b](0, 0) / volume;
    bin.hoop_stress = cylindrical[b](1, 1) / volume;
    bin.contacts = std::size_t(cartesian[b].n_contacts());
  }
  return bins;
}

}  // namespace fdcosim::dem
