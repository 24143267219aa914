#include "fdcosim/dem/scenes/packing.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace fdcosim::dem {

namespace {

constexpr double pi = 3.14159265358979323846;

Vec3 to_vec(const std::array<double, 3>& a) { return Vec3(a[0], a[1], a[2]); }

// Hash grid of the spheres placed so far, for the overlap test.
class InsertionGrid {
 public:
  InsertionGrid(const Box& box, double cell_size) : origin_(to_vec(box.lower)), cell_(cell_size) {}
  void insert(std::size_t index, const Vec3& x) { cells_[key(cell_of(x))].push_back(index); }
  template <class F>
  bool any_near(const Vec3& x, F&& overlaps) const {
    const auto c = cell_of(x);
    for (long i = c[0] - 1; i <= c[0] + 1; ++i)
      for (long j = c[1] - 1; j <= c[1] + 1; ++j)
        for (long k = c[2] - 1; k <= c[2] + 1; ++k) {
          const auto found = cells_.find(key({i, j, k}));
          if (found == cells_.end()) continue;
          for (std::size_t index : found->second)
            if (overlaps(index)) return true;
        }
    return false;
  }

 private:
  std::array<long, 3> cell_of(const Vec3& x) const {
    return {long(std::floor((x[0] - origin_[0]) / cell_)), long(std::floor((x[1] - origin_[1]) / cell_)),
            long(std::floor((x[2] - origin_[2]) / cell_))};
  }
  static std::uint64_t key(const std::array<long, 3>& c) {
    return (std::uint64_t(c[0] + (1 << 20)) << 42) ^ (std::uint64_t(c[1] + (1 << 20)) << 21) ^
           std::uint64_t(c[2] + (1 << 20));
  }
  Vec3 origin_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

// The solid fraction, at a distance `depth` from a plane, of spheres of
// radius a centred on its other side (as a fraction of their own solid
// fraction): the part of a sphere of radius a about the point that lies
// beyond the plane, a cap, (a − h)² (2a + h) / 4a³ for h < a.
double cap_fraction(double depth, double a) {
  if (depth >= a || a <= 0.0) return 0.0;
  const double h = std::max(depth, 0.0);
  return (a - h) * (a - h) * (2.0 * a + h) / (4.0 * a * a * a);
}

}  // namespace

bool CylinderRegion::overlaps(const Vec3& x, double r) const {
  const Vec3 relative = x - start;
  const double along = relative.dot(axis);
  if (along < -r || along > length + r) return false;
  const double across = (relative - along * axis).norm();
  if (along >= 0.0 && along <= length) return across < radius + r;
  // Beyond an end face: distance to the end disc.
  const double axial_gap = along < 0.0 ? -along : along - length;
  const double radial_gap = std::max(0.0, across - radius);
  return axial_gap * axial_gap + radial_gap * radial_gap < r * r;
}

double CylinderRegion::volume_in(const Box& box) const {
  // Clip the axis segment to the box (slab test), then π R² × clipped length.
  double t0 = 0.0, t1 = length;
  for (int d = 0; d < 3; ++d) {
    if (std::abs(axis[d]) < 1e-15) continue;
    double a = (box.lower[d] - start[d]) / axis[d];
    double b = (box.upper[d] - start[d]) / axis[d];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 > t0 ? pi * radius * radius * (t1 - t0) : 0.0;
}

double container_volume(const Box& box, const std::optional<CylinderRegion>& pipe) {
  return box.volume() - (pipe ? pipe->volume_in(box) : 0.0);
}

double solid_volume(const ParticleStore& particles) {
  double sum = 0.0;
  for (double r : particles.radius) sum += 4.0 / 3.0 * pi * r * r * r;
  return sum;
}

double shell_volume(const ShellZone& shell, const CylinderRegion& pipe, const Box& box, double extra) {
  CylinderRegion outer = pipe;
  outer.radius = pipe.radius + shell.thickness + extra;
  return outer.volume_in(box) - pipe.volume_in(box);
}

std::vector<ParticleSizeDistribution::Row> transition_grading(const std::vector<ParticleSizeDistribution::Row>& fine,
                                                              const ParticleSizeDistribution& coarse) {
  const ParticleSizeDistribution shell(fine);
  std::vector<double> levels;
  for (const auto& row : fine) levels.push_back(row.percent_passing);
  for (const auto& row : coarse.rows()) levels.push_back(row.percent_passing);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  std::vector<ParticleSizeDistribution::Row> rows;
  for (double level : levels)
    rows.push_back({std::sqrt(shell.diameter_at_fraction(level / 100.0) * coarse.diameter_at_fraction(level / 100.0)),
                    level});
  return rows;
}

Packing make_cloud(const ParticleSizeDistribution& distribution, const CloudSettings& settings,
                   std::size_t* shell_grains) {
  if (!(settings.box.volume() > 0.0)) throw std::invalid_argument("cloud: the box has no volume");
  if (!(settings.porosity > 0.0 && settings.porosity < 1.0)) {
    throw std::invalid_argument("cloud: porosity must be in (0, 1)");
  }
  if (settings.shell && (!settings.pipe || std::abs(settings.pipe->axis.x()) < 1.0 - 1e-12)) {
    throw std::invalid_argument("cloud: a shell needs a pipe along x");
  }
  const double pores = container_volume(settings.box, settings.pipe);
  const double solid = (1.0 - settings.porosity) * pores;
  // The zones, from the pipe outwards: the shell (0), the graded transition
  // ring when it has a thickness (1), the bulk (2). Each zone holds the
  // solid of its own volume in its own grading; the merged list is placed
  // largest first (random sequential insertion finds room for the small
  // ones between the large).
  enum : int { kShell = 0, kTransition = 1, kBulk = 2 };
  struct Grain {
    double diameter;
    int zone;
  };
  // Σ r⁴ / Σ r³ of a zone's grains: the radius of its grading as its solid sees it.
  const auto volume_weighted_radius = [](const std::vector<Grain>& list, int zone) {
    double r4 = 0.0, r3 = 0.0;
    for (const Grain& g : list) {
      if (g.zone != zone) continue;
      const double r = 0.5 * g.diameter;
      r3 += r * r * r;
      r4 += r * r * r * r;
    }
    return r3 > 0.0 ? r4 / r3 : 0.0;
  };
  const double transition = settings.shell ? settings.shell->transition : 0.0;
  const double shell_part = settings.shell ? shell_volume(*settings.shell, *settings.pipe, settings.box) : 0.0;
  const double inner_part =  // the shell and its transition ring
      transition > 0.0 ? shell_volume(*settings.shell, *settings.pipe, settings.box, transition) : shell_part;
  std::vector<Grain> grains;
  for (double d : distribution.sample_diameters((1.0 - settings.porosity) * (pores - inner_part), settings.seed))
    grains.push_back({d, kBulk});
  // Each boundary is blended over the outer zone's radius a: the outer
  // zone's grains centred outside it reach into the inner zone, so that their
  // solid fraction at a distance h inside is φ cap_fraction(h, a), and just
  // outside it they leave as much unfilled (the caps of the centres that
  // would lie inside). The inner zone's grains fill what the outer leave: a
  // centre at h inside is kept with probability 1 − cap_fraction(h, a), one
  // at h outside (up to a) with cap_fraction(h, a). The two profiles are
  // mirror images about the boundary, so each zone's budget stays that of
  // its own volume. This places the grains without a layer; growing and
  // compacting them still packs denser where two gradings far apart mix
  // (0.025 for sizes 2 apart, 0.05 for the cases' 2.7 across one boundary),
  // which the transition ring, a grading halfway between (ShellZone),
  // spreads over two boundaries of about 1.6 each (docs/validation.md).
  // Per zone: its inner edge (distance from the pipe's surface), the blend
  // radius there (its own grains' radius), and the zone outside it (-1: none).
  double edge[3] = {0.0, 0.0, 0.0}, blend[3] = {0.0, 0.0, 0.0};
  int outside_of[3] = {kBulk, kBulk, -1};
  if (settings.shell) {
    edge[kTransition] = settings.shell->thickness;
    edge[kBulk] = settings.shell->thickness + transition;
    blend[kBulk] = volume_weighted_radius(grains, kBulk);
    if (transition > 0.0) {
      const ParticleSizeDistribution graded(transition_grading(settings.shell->psd, distribution));
      for (double d : graded.sample_diameters((1.0 - settings.porosity) * (inner_part - shell_part), settings.seed + 2))
        grains.push_back({d, kTransition});
      blend[kTransition] = volume_weighted_radius(grains, kTransition);
      outside_of[kShell] = kTransition;
    }
    const ParticleSizeDistribution fine(settings.shell->psd);
    for (double d : fine.sample_diameters((1.0 - settings.porosity) * shell_part, settings.seed + 1))
      grains.push_back({d, kShell});
    std::stable_sort(grains.begin(), grains.end(),
                     [](const Grain& a, const Grain& b) { return a.diameter > b.diameter; });
  }
  Box box = settings.box;
  if (settings.loose_porosity > settings.porosity) {
    if (settings.loose_porosity >= 1.0) throw std::invalid_argument("cloud: loose porosity must be < 1");
    const double footprint = (box.upper[0] - box.lower[0]) * (box.upper[1] - box.lower[1]);
    const double extra = solid / (1.0 - settings.loose_porosity) - container_volume(box, settings.pipe);
    box.upper[2] += extra / footprint;
  }
  // The cloud's box is raised along z, and the bed's compaction then
  // shortens every vertical distance by about raised / packed height: the
  // zones are drawn that much taller in the cloud (ellipses, their vertical
  // semi-axes stretched) so that they end round.
  const double vertical_stretch =
      (box.upper[2] - box.lower[2]) / (settings.box.upper[2] - settings.box.lower[2]);
  const double scale = settings.radius_scale;
  const double largest = 0.5 * grains.front().diameter * scale;
  InsertionGrid grid(box, 2.0 * largest);
  std::mt19937_64 random(settings.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Where a grain of an inner zone is drawn: the bounding box of its outer
  // blend (the stretched ellipse around the axis), clipped to the box.
  Box zone_bounds[3] = {box, box, box};
  if (settings.shell) {
    const CylinderRegion& pipe = *settings.pipe;
    for (int zone : {kShell, kTransition}) {
      const int outside = outside_of[zone];
      const double outer = pipe.radius + edge[outside] + blend[outside];
      zone_bounds[zone].lower[1] = std::max(box.lower[1], pipe.start.y() - outer);
      zone_bounds[zone].upper[1] = std::min(box.upper[1], pipe.start.y() + outer);
      zone_bounds[zone].lower[2] = std::max(box.lower[2], pipe.start.z() - outer * vertical_stretch);
      zone_bounds[zone].upper[2] = std::min(box.upper[2], pipe.start.z() + outer * vertical_stretch);
    }
  }
  if (shell_grains != nullptr)
    *shell_grains =
        std::size_t(std::count_if(grains.begin(), grains.end(), [](const Grain& g) { return g.zone == kShell; }));
  Packing cloud;
  cloud.box = box;
  cloud.positions.reserve(grains.size());
  cloud.radii.reserve(grains.size());
  for (const Grain& grain : grains) {
    const double r = 0.5 * grain.diameter * scale;
    const Box& region = zone_bounds[grain.zone];
    bool placed = false;
    for (int attempt = 0; attempt < settings.max_attempts && !placed; ++attempt) {
      Vec3 x;
      for (int k = 0; k < 3; ++k) {
        const double span = region.upper[k] - region.lower[k] - 2.0 * r;
        if (span <= 0.0) throw std::invalid_argument("cloud: a particle is larger than the box");
        x[k] = region.lower[k] + r + span * unit(random);
      }
      if (settings.pipe && settings.pipe->overlaps(x, r)) continue;
      if (settings.shell) {
        const double dy = x.y() - settings.pipe->start.y(), dz = x.z() - settings.pipe->start.z();
        // distance from the pipe's surface (in the cloud's stretched frame)
        const double from_pipe = std::hypot(dy, dz / vertical_stretch) - settings.pipe->radius;
        if (grain.zone != kShell && from_pipe < edge[grain.zone]) continue;  // its inner edge: sharp
        const int outside = outside_of[grain.zone];
        if (outside >= 0) {  // its outer edge: blended over the outer zone's radius
          const double beyond = from_pipe - edge[outside], a = blend[outside];
          if (beyond >= a) continue;
          const double keep = beyond < 0.0 ? 1.0 - cap_fraction(-beyond, a) : cap_fraction(beyond, a);
          if (unit(random) >= keep) continue;
        }
      }
      const bool blocked = grid.any_near(x, [&](std::size_t j) {
        const double reach = r + scale * cloud.radii[j];
        return (to_vec(cloud.positions[j]) - x).squaredNorm() < reach * reach;
      });
      if (blocked) continue;
      grid.insert(cloud.size(), x);
      cloud.add({x[0], x[1], x[2]}, 0.5 * grain.diameter);
      placed = true;
    }
    if (!placed) {
      throw std::runtime_error("cloud: no room for sphere " + std::to_string(cloud.size() + 1) +
                               " of " + std::to_string(grains.size()) +
                               (grain.zone == kShell        ? " (in the shell)"
                                : grain.zone == kTransition ? " (in the shell's transition ring)"
                                                            : "") +
                               " after " + std::to_string(settings.max_attempts) +
                               " tries; lower radius_scale or enlarge the box");
    }
  }
  return cloud;
}

}  // namespace fdcosim::dem
