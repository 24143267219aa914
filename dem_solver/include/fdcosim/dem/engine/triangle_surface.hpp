// A moving surface of triangles that the spheres touch: the interface
// elements of the FE pipe (vertex positions and velocities set by the coupler
// every step, paper §2.3 and eq. 12) or a prescribed rigid motion (the steel
// pipe of Meidani, Meguid & Chouinard 2017).
//
// Contact rule: one contact per (particle, surface), at the point of the
// WHOLE surface closest to the sphere centre. The closest point lies on a
// face, an edge or a vertex of some triangle; whichever it is, it is one
// point, so a contact through a shared edge or vertex is never counted twice,
// and the overlap and normal vary continuously as a sphere moves from one
// triangle to the next (the closest-point distance to a triangulated surface
// is continuous). A face contact gives the sphere–plane answer and an edge or
// vertex contact the sphere–line / sphere–point (sphere–sphere with a rigid
// point) answer. The history (tangential spring F_T) is kept per particle and
// per surface, not per triangle, so it survives the passage across a shared
// edge: a sphere sliding over the surface feels no jump. The rule is exact for
// convex and for mildly curved surfaces such as the pipe seen from the soil;
// a sphere touching two faces of a sharp concave fold would see only the
// nearer one (such scenes use planar walls, not one triangulated surface).
//
// Contact law: the particles' own (contact_law.hpp, eq. 1–8) with the
// interface material pair (paper Table 2: E = 150 MPa, α = 0.7, μ = 40°, no
// rolling resistance); the pair's WallStiffness chooses K_N (rigid: 2 E r,
// the paper's "equal to that of the discrete particles"; yade_facet: 4/3 E r).
//
// Force distribution (paper eq. 13): the force of a contact on the surface is
// shared among the three vertices of its triangle with the linear shape
// functions N_i at the contact point (its barycentric coordinates), so the
// vertex forces add up to the contact force and, since Σ N_i x_i = x_contact,
// they have its moment about any point. The surface velocity at the contact
// point is interpolated with the same N_i (for the tangential increment).
//
// Tunnelling: a sphere centre that crossed the plane of a triangle inside the
// triangle during the step (relative to the triangle's own motion) is a
// tunnelling event; it is recorded with the particle id, triangle and step and
// counted, never dropped silently (see tunnel_events()).
#pragma once

#include <fdcosim/dem/engine/boundary.hpp>
#include <fdcosim/dem/engine/contact_history.hpp>
#include <fdcosim/dem/engine/contact_law.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fdcosim::dem {

class MaterialTable;

/// A particle centre that passed through a triangle during a step.
struct TunnelEvent {
  std::uint32_t particle_id;
  std::uint32_t triangle;
  std::int64_t step;
};

/// Per-particle state of a surface contact, carried from step to step.
struct SurfaceContactState {
  ContactHistory history;
  Vec3 normal = Vec3::Zero();  ///< contact normal at the last step (frame rotation)
  std::uint32_t triangle = 0;  ///< triangle of the closest point at the last step
};

/// The surface as one rigid body free to translate along z only: the stand-in
/// for the pipe while the bed settles around it (paper §3.3: the coupled
/// model "is allowed to freely settle under gravity"; a stand-in held in
/// place would leave the soil under it to settle away). Leapfrog as the
/// grains (integrator.hpp): a = F_z / m + g_z with F_z the soil's force on
/// the surface, a ← a (1 − λ sign(a (v + a dt/2))), v += a dt, z += v dt.
struct VerticalFreedom {
  double mass = 0.0;           ///< kg, > 0
  double gravity_z = -9.81;    ///< m/s²
  double local_damping = 0.2;  ///< Cundall's λ, as the grains'
};

/// One contact of this step, after the force evaluation.
struct SurfaceContact {
  std::uint32_t slot = 0;
  std::uint32_t triangle = 0;
  std::array<double, 3> shape{0.0, 0.0, 0.0};  ///< N_i at the contact point (eq. 13)
  Vec3 point = Vec3::Zero();                   ///< contact point on the surface
  Vec3 normal = Vec3::Zero();  ///< unit, from the surface to the sphere centre
  double overlap = 0.0;
  Vec3 force_on_surface = Vec3::Zero();  ///< F_N + F_T acting on the surface
  double normal_force = 0.0;
  double spring = 0.0;  ///< max(K_N, K_T): the contact's stiffness against the surface's motion
};

class TriangleSurface : public Boundary {
 public:
  using Triangle = std::array<std::uint32_t, 3>;

  /// A surface of `n_vertices` vertices (all at the origin until set) and the
  /// given triangles (vertex indices, counter-clockwise seen from the soil
  /// side by convention; the contact itself is two-sided).
  TriangleSurface(std::string name, std::size_t n_vertices, std::vector<Triangle> triangles,
                  std::uint16_t material);

  std::string name() const override { return name_; }
  std::uint16_t material() const { return material_; }
  std::size_t n_vertices() const { return positions_.size(); }
  std::size_t n_triangles() const { return triangles_.size(); }
  const std::vector<Triangle>& triangles() const { return triangles_; }
  const std::vector<Vec3>& positions() const { return positions_; }
  const std::vector<Vec3>& velocities() const { return velocities_; }

  /// Sets the vertex positions at the current time and their velocities
  /// (those of the step now starting). Sizes must equal n_vertices().
  void set_vertices(const std::vector<Vec3>& positions, const std::vector<Vec3>& velocities);
  /// The same from flat x,y,z arrays (the coupler's payload).
  void set_vertices(const double* positions_xyz, const double* velocities_xyz);
  /// Moves every vertex by velocity·dt and keeps the velocities (prescribed
  /// rigid or affine motion between two calls of set_vertices).
  void advance_vertices(double dt);
  /// true: advance() moves the vertices with their velocities after every
  /// step (a prescribed motion, e.g. the rigid pipe pulled at constant
  /// speed); false (default): the vertices stay until set_vertices() (the
  /// coupler sets them before every step).
  void set_advance_with_velocities(bool on);
  /// Lets the surface move as a rigid body along z under its contact forces
  /// and weight (VerticalFreedom), from rest; std::nullopt holds it where it
  /// is. Excludes set_advance_with_velocities(true).
  void set_vertical_freedom(const std::optional<VerticalFreedom>& freedom);
  /// Distance moved along z since set_vertical_freedom, m (negative: down).
  double vertical_offset() const { return vertical_offset_; }
  double vertical_velocity() const { return vertical_velocity_; }
  /// F_z of the contacts + m g_z at the last step, N (0 at equilibrium).
  double net_vertical_force() const { return net_vertical_force_; }

  // Boundary interface (boundary.hpp).
  void on_rebuild(const RebuildContext& context) override;
  double displacement_since_rebuild() const override;
  /// Twice the fastest vertex speed times dt.
  double motion_bound(double dt) const override;
  void add_contact_forces(ParticleStore& particles, const StepContext& context) override;
  void advance(const ParticleStore& particles, const StepContext& context) override;
  Vec3 force() const override { return total_force(); }
  /// This step's contacts (the whole run's when distributed: the sum over the ranks).
  std::size_t n_contacts() const override { return static_cast<std::size_t>(sums_.contacts + 0.5); }
  /// Σ F_N over this step's contacts, N (the ranks' sum when distributed).
  double normal_force_sum() const { return sums_.normal_force; }
  /// Particles that crossed the surface since the start (the ranks' sum when
  /// distributed; n_tunnelled() is this rank's).
  std::size_t tunnelled_in_run() const { return static_cast<std::size_t>(sums_.tunnel_events + 0.5); }
  void collect_history(std::vector<BoundaryHistoryEntry>& out) const override;
  void pack_sums(std::vector<double>& values) const override;
  void unpack_sums(const double*& cursor) override;
  std::size_t n_tunnelled() const override { return n_tunnel_events_; }
  /// The work the surface's motion has done on the particles since the
  /// simulation's energy bookkeeping started (J; its part of the ledger's
  /// boundary_work, energy.hpp). A coupled run sets it against the FE's
  /// work of the soil's forces on the pipe.
  double work_on_particles() const { return work_on_particles_; }
  void reset_work_on_particles() { work_on_particles_ = 0.0; }
  std::string first_tunnelling() const override;
  std::size_t memory_bytes() const override;

  /// The same without a Simulation (tests): candidates are the particles
  /// within the surface's bounding box grown by max radius + skin.
  /// Only slots [0, n_owned) are candidates (a distributed run's own grains).
  void refresh_candidates(const ParticleStore& particles, double skin,
                          std::size_t n_owned = static_cast<std::size_t>(-1));
  /// Finds this step's contacts among the candidates, evaluates the contact
  /// law and adds the forces and torques to the particles, the forces to the
  /// vertices; `energy` may be null.
  void interact(ParticleStore& particles, const MaterialTable& materials, double dt,
                std::int64_t step, EnergyLedger* energy = nullptr);

  /// Results of the last interact() (the ranks' sums when distributed).
  const std::vector<Vec3>& vertex_forces() const { return vertex_forces_; }
  /// Per vertex, S_v = sum over the contacts of N_v max(K_N, K_T): the
  /// Gershgorin row sum of the contact springs seen by the vertex's motion
  /// (the block N_v N_w (K_N n n^T + K_T (I - n n^T)) has norm N_v N_w
  /// max(K_N, K_T), and the N_w of a contact sum to 1), N/m.
  const std::vector<double>& vertex_stiffness() const { return vertex_stiffness_; }
  /// This rank's contacts of the last step.
  const std::vector<SurfaceContact>& contacts() const { return contacts_; }
  /// The soil's force on the surface (the ranks' sum when distributed).
  Vec3 total_force() const { return sums_.force; }
  /// Moment of the contact forces about `origin` (Σ x_c × F_c, equal to
  /// Σ x_i × F_i of the vertex forces) plus the contact couples.
  Vec3 total_moment(const Vec3& origin) const;
  /// Power of the contact forces on the moving surface at the last step
  /// (Σ F_i · v_i over the vertices), W; the surface does minus this on the soil.
  double last_power_on_surface() const;

  const std::vector<TunnelEvent>& tunnel_events() const { return tunnel_events_; }
  std::size_t n_tunnel_events() const { return n_tunnel_events_; }
  /// For restart files: the work on the particles and the tunnelling record.
  void restore_counters(double work_on_particles, std::size_t n_tunnel_events, std::vector<TunnelEvent> kept_events) {
    work_on_particles_ = work_on_particles;
    n_tunnel_events_ = n_tunnel_events;
    tunnel_events_ = std::move(kept_events);
  }

  /// State for restart files.
  ParticleKeyedHistory<SurfaceContactState>& history() { return history_; }
  const ParticleKeyedHistory<SurfaceContactState>& history() const { return history_; }

 private:
  struct Candidate {
    std::int32_t triangle = -1;   ///< triangle of the closest point, -1: no contact
    std::int32_t tunnelled = -1;  ///< triangle the centre passed through, -1: none
    double distance2 = 0.0;
  };
  void rebuild_grid(double reach);
  bool grid_cell_of(const Vec3& x, std::size_t& cell) const;
  void find_closest(const ParticleStore& particles, double dt);
  void collect_contacts(const ParticleStore& particles, std::int64_t step);
  void release_separated(const ParticleStore& particles, const MaterialTable& materials, double dt,
                         EnergyLedger& energy) const;

  std::string name_;
  std::uint16_t material_;
  std::vector<Triangle> triangles_;
  std::vector<Vec3> positions_;
  std::vector<Vec3> velocities_;
  std::vector<Vec3> positions_at_rebuild_;
  bool advance_with_velocities_ = false;
  std::optional<VerticalFreedom> vertical_;
  double vertical_offset_ = 0.0, vertical_velocity_ = 0.0, net_vertical_force_ = 0.0;
  // A Verlet list of the surface: at each neighbour-list rebuild, the
  // particles within r + skin of a triangle and, for each (compressed rows,
  // ascending), those triangles. Until the next rebuild neither a particle
  // nor a vertex moves by more than skin/2 (Simulation::rebuild_due), so no
  // other triangle can come within r of the particle: a step tests only
  // these, the same contacts as testing them all.
  std::vector<std::uint32_t> candidates_;  // slots, ascending
  std::vector<std::uint32_t> candidate_start_{0};
  std::vector<std::uint32_t> candidate_triangles_;

  // Uniform grid over the surface's bounding box grown by the largest
  // particle radius and the skin; each cell lists the triangles whose grown
  // bounding boxes overlap it (compressed rows). Built at each rebuild, to
  // find the candidates' triangles.
  Vec3 grid_origin_ = Vec3::Zero();
  double cell_size_ = 1.0;
  std::array<std::size_t, 3> grid_dims_{0, 0, 0};
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_triangles_;
  std::vector<std::uint32_t> next_fill_;

  std::vector<Candidate> closest_;  // per candidate
  std::vector<SurfaceContact> contacts_;
  ParticleKeyedHistory<SurfaceContactState> history_;
  std::vector<ParticleKeyedHistory<SurfaceContactState>::Entry> next_history_;
  std::vector<ParticleKeyedHistory<SurfaceContactState>::Entry> separated_;
  std::vector<Vec3> vertex_forces_;
  std::vector<double> vertex_stiffness_;
  std::vector<Vec3> contact_couples_;
  struct ContactEnergy {
    double normal = 0.0, tangential = 0.0, rolling = 0.0;
    double friction = 0.0, rolling_slip = 0.0, work_on_particle = 0.0;
  };
  std::vector<ContactEnergy> contact_energy_;
  double work_on_particles_ = 0.0;
  // What the ranks sum in a step (this rank's until unpack_sums replaces them).
  struct Sums {
    Vec3 force = Vec3::Zero();
    double contacts = 0.0, normal_force = 0.0, tunnel_events = 0.0, step_work = 0.0;
  } sums_;
  std::vector<TunnelEvent> tunnel_events_;  // the first ones, kept for the report
  std::size_t n_tunnel_events_ = 0;
};

/// A closed-side cylinder surface (the pipe's outer wall) of radius `radius`
/// from `start` to `start + length·axis`, with `n_around` vertices around
/// and `n_along` + 1 rings along; triangles face outwards. Vertex k of ring j
/// is at index j·n_around + k.
TriangleSurface make_cylinder_surface(const std::string& name, const Vec3& start, const Vec3& axis,
                                      double length, double radius, std::size_t n_around,
                                      std::size_t n_along, std::uint16_t material);

}  // namespace fdcosim::dem
