// Materials of the DEM and the contact properties of each pair of them
// (soil–soil, soil–wall, soil–interface): the parameters of the paper's
// contact law, eq. 1–8 and Table 2, kept apart from the per-contact state
// (contact_history.hpp), as MercuryDPM keeps a Species apart from an
// Interaction.
//
// Where YADE 2023.02a (the code the paper modified, and our speed and physics
// reference) differs from the paper's equations, the paper is the default and
// YADE's form is an option, so that a scene can be compared with YADE exactly:
//   - rolling stiffness: paper eq. 8  K_r = β_r ((r1+r2)/2)² K_T,
//                        YADE         K_r = β_r r1 r2 K_T;
//   - rolling limit:     paper eq. 7  M_lim = η_r F_N (r1+r2)/2,
//                        YADE         M_lim = η_r F_N min(r1, r2);
//   - twisting moment:   not in the paper; YADE's CohFrictMat adds an elastic
//                        twist spring K_tw = α_tw r1 r2 K_T (α_tw = 2 by
//                        default, unlimited when η_tw < 0);
//   - wall stiffness:    see WallStiffness.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fdcosim::dem {

/// The solid a particle or a boundary is made of.
struct Material {
  std::string name = "soil";
  double young_modulus = 150e6;  ///< E_i of eq. 4, Pa (paper Table 2)
  double density = 2720.0;       ///< kg/m³ (specific gravity 2.72, paper Table 1)
};

/// How the rolling stiffness of a contact is formed.
enum class RollingStiffness : std::uint8_t {
  paper_eq8,  ///< K_r = β_r ((r1+r2)/2)² K_T (paper eq. 8)
  yade,       ///< K_r = β_r r1 r2 K_T (YADE Ip2_CohFrictMat_CohFrictMat_CohFrictPhys)
};

/// How the limit of the rolling moment is formed.
enum class RollingLimit : std::uint8_t {
  paper_eq7,  ///< M_lim = η_r F_N (r1+r2)/2 (paper eq. 7)
  yade,       ///< M_lim = η_r F_N min(r1, r2) (YADE maxRollPl = min(η r1, η r2))
};

/// The normal stiffness of a sphere–boundary contact, K_N = K_s K_b/(K_s+K_b)
/// with the sphere's K_s = 2 E_s r (eq. 4) and the boundary's K_b = 2 E_b r_b,
/// where the boundary's equivalent radius r_b is:
enum class WallStiffness : std::uint8_t {
  /// r_b → ∞: the boundary is rigid and K_N = 2 E_s r, the particle's own
  /// stiffness ("equal to that of the discrete particles", paper §2.3).
  rigid,
  /// r_b = r: YADE's Ig2_Box_Sphere_ScGeom (radius1 = radius2 = r), so
  /// K_N = E r for equal moduli. The bench's box walls use this.
  yade_box,
  /// r_b = 2 r: YADE's Ig2_Facet_Sphere_ScGeom, K_N = 4/3 E r for equal moduli.
  yade_facet,
};

/// Contact properties of one pair of materials (symmetric).
struct PairProperties {
  double stiffness_ratio = 0.7;        ///< α = K_T / K_N (paper Table 2)
  double friction_angle = 0.7853981633974483;  ///< micro friction angle, rad (eq. 5)
  bool rolling = true;                 ///< rolling resistance on (eq. 6–8)
  double rolling_stiffness = 0.15;     ///< β_r (eq. 8)
  double rolling_limit = 1.0;          ///< η_r (eq. 7); < 0: no limit
  RollingStiffness rolling_stiffness_form = RollingStiffness::paper_eq8;
  RollingLimit rolling_limit_form = RollingLimit::paper_eq7;
  bool twisting = false;               ///< YADE's twist spring (not in the paper)
  double twisting_stiffness = 2.0;     ///< α_tw: K_tw = α_tw r1 r2 K_T
  double twisting_limit = -1.0;        ///< η_tw: |M_tw| ≤ η_tw F_N min(r1,r2); < 0: no limit
  WallStiffness wall_stiffness = WallStiffness::rigid;  ///< used when one side is a boundary
};

/// The materials of a scene and the properties of every pair of them.
class MaterialTable {
 public:
  /// Adds a material; returns its index. Every pair involving the new
  /// material gets `defaults` until set_pair is called.
  std::uint16_t add(const Material& material, const PairProperties& defaults = {});
  void set_pair(std::uint16_t a, std::uint16_t b, const PairProperties& properties);

  std::size_t size() const { return materials_.size(); }
  const Material& material(std::uint16_t index) const { return materials_.at(index); }
  const PairProperties& pair(std::uint16_t a, std::uint16_t b) const {
    return pairs_[static_cast<std::size_t>(a) * materials_.size() + b];
  }
  /// Index of the material with this name; throws std::out_of_range.
  std::uint16_t find(const std::string& name) const;

  /// The whole pair table uses no rolling / no twisting / no friction: the
  /// simulation then runs the cheaper contact kernel.
  bool any_rolling() const;
  bool any_twisting() const;

 private:
  std::vector<Material> materials_;
  std::vector<PairProperties> pairs_;  // size() × size(), symmetric
};

}  // namespace fdcosim::dem
