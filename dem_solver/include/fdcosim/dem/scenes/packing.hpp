// Packing generation by radius expansion (paper §3.1): a non-contacting cloud
// of spheres following a sieve curve, none inside the pipe, whose final radii
// fill the pore space to the target porosity (0.41, Table 1); the radii are
// then grown in the box and the assembly settled (packing_generator.hpp).
#pragma once

#include <fdcosim/dem/io/particle_io.hpp>
#include <fdcosim/dem/engine/particle_size_distribution.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace fdcosim::dem {

/// A solid cylinder (the pipe) that particles may not occupy.
struct CylinderRegion {
  Vec3 start = Vec3::Zero();
  Vec3 axis = Vec3::UnitX();  ///< unit
  double length = 0.0;
  double radius = 0.0;

  /// Whether a sphere of radius r at x overlaps the cylinder.
  bool overlaps(const Vec3& x, double r) const;
  /// Volume of the part of the cylinder inside the box (exact when the
  /// axis is along a box axis and the cross-section lies inside the box,
  /// the case of every scene; otherwise the axial clip only).
  double volume_in(const Box& box) const;
};

/// A zoned packing: finer grains in a shell around the pipe, where the soil
/// shears as the pipe is pulled, and the bulk grading beyond it (where the
/// soil only carries the surcharge). The shell reaches `thickness` from the
/// pipe's surface; each zone holds the solid of its own volume at the target
/// porosity, and the finer grains fill each boundary's first coarse radius
/// on either side where the coarser leave room. Two gradings far apart pack
/// denser where they mix (0.05 at the cases' size ratio of 2.7), so a ring
/// of `transition` beyond the shell holds a grading halfway between the
/// two, its diameter at each percentage passing the geometric mean of
/// theirs (transition_grading): two boundaries of a ratio of about 1.6
/// instead of one of 2.7 (docs/validation.md, "Zoned packings: the boundary").
struct ShellZone {
  double thickness = 0.0;   ///< m, from the pipe's outer surface
  double transition = 0.0;  ///< m, the graded ring beyond the shell (0: none)
  std::vector<ParticleSizeDistribution::Row> psd;
};

struct CloudSettings {
  Box box;
  std::optional<CylinderRegion> pipe;
  /// A zoned packing (needs `pipe`, whose axis must run along x).
  std::optional<ShellZone> shell;
  /// Porosity the final radii give in the box (less the pipe).
  double porosity = 0.41;
  /// When above `porosity`: the cloud is placed in the box raised along z
  /// until the final radii would fill it at this looser porosity, so that
  /// growing the radii cannot jam the assembly (the top wall then comes down
  /// onto it). The returned packing's box is the raised one.
  double loose_porosity = 0.0;
  /// The cloud is placed at radius_scale × the final radii so that random
  /// sequential insertion finds room (solid fraction (1−n)·s³ ≈ 0.25 at the
  /// default, well below its jamming limit near 0.38).
  double radius_scale = 0.75;
  std::uint64_t seed = 1;
  /// Tries per sphere before giving up with an error.
  int max_attempts = 20000;
};

/// Spheres at their positions with their FINAL radii: none overlaps another,
/// a wall or the pipe when shrunk by settings.radius_scale. With a shell, the
/// grains of `distribution` fill the box outside it and those of the shell's
/// grading the shell, each to the target porosity of its zone's volume, the
/// boundary blended over a coarse grain's radius (packing.cpp); the number of
/// the shell's grains goes to `shell_grains` if given.
Packing make_cloud(const ParticleSizeDistribution& distribution, const CloudSettings& settings,
                   std::size_t* shell_grains = nullptr);

/// Volume of the shell in the packed box: π((R+t+extra)² − R²) × the pipe's
/// length inside it (the cross-section must lie inside the box); `extra`
/// reaches beyond the shell (its transition ring: shell.transition).
double shell_volume(const ShellZone& shell, const CylinderRegion& pipe, const Box& box, double extra = 0.0);

/// The transition ring's grading: at each percentage passing of either
/// curve, the geometric mean of the two curves' diameters there.
std::vector<ParticleSizeDistribution::Row> transition_grading(const std::vector<ParticleSizeDistribution::Row>& fine,
                                                              const ParticleSizeDistribution& coarse);

/// Pore volume of the box: its volume less the pipe's part inside it, m³.
double container_volume(const Box& box, const std::optional<CylinderRegion>& pipe);

/// Σ 4/3 π r³ of the particles, m³.
double solid_volume(const ParticleStore& particles);

}  // namespace fdcosim::dem
