// Staged generation of a packing at a target porosity and at the stresses of
// gravity and surcharge (paper §3.1 and §3.3).
//
// Why staged. Growing radii in a closed box to porosity 0.41 jams the
// assembly and locks in contact stresses of MPa order, far from the 5–11 kPa
// of Table 3; depositing under gravity with the paper's friction (45°) and
// rolling resistance (β_r 0.15) leaves a loose bed (porosity ≈ 0.48). So:
//
//   1. grow:    the cloud (packing.hpp) is grown from its scaled radii to the
//               final radii under gravity, the top wall servo-controlled to
//               the surcharge (so no stress can be locked in: an overfull box
//               pushes the top wall up), at the deposition friction and
//               without rolling resistance; then settled;
//   2. compact: while the porosity is above the target, the friction (tan μ)
//               is lowered by a factor and the bed settled again under the
//               same surcharge (the YADE triaxial-script method of reaching a
//               porosity by reducing the compaction friction); the bed
//               densifies monotonically towards the target from above. The
//               friction is lowered only after a round that ended with the
//               bed no longer densifying (at rest, or its porosity no longer
//               falling), and a round stops when the target is reached;
//   3. restore: friction and rolling resistance back to the soil's values
//               (the contacts keep their forces; Coulomb limits grow), then
//               settled until the unbalanced-force ratio is below the
//               threshold.
//
// After each stage a StageReport gives the porosity, the mean stress
// (Love–Weber average of the sphere–sphere contacts over the pore-space
// volume, stress_measure.hpp), the vertical wall stresses and the unbalanced
// force ratio, so the state the packing is left in is never a surprise.
#pragma once

#include <fdcosim/dem/scenes/box_scene.hpp>
#include <fdcosim/dem/engine/simulation.hpp>

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace fdcosim::dem {

struct GenerationSettings {
  double target_porosity = 0.41;     ///< Table 1
  double porosity_tolerance = 0.005;
  /// Friction angle while growing and depositing, rad; compaction lowers it.
  double deposition_friction_angle = 0.7853981633974483;  // 45°
  /// tan μ is multiplied by this each compaction round.
  double friction_reduction = 0.8;
  int max_compaction_rounds = 25;
  /// Duration of the radius growth, s.
  double growth_time = 0.03;
  /// The final settle ends when the unbalanced force ratio is below this ...
  double unbalanced_threshold = 0.01;
  /// ... the growth and compaction settles when it is below this (they only
  /// need the porosity, which is stable well before full equilibrium) ...
  double stage_unbalanced_threshold = 0.03;
  /// ... and lasts at least min_settle_time and at most max_settle_time, s.
  double min_settle_time = 0.01;
  double max_settle_time = 0.3;
  /// Steps between two checks of the unbalanced force ratio.
  std::int64_t check_interval = 200;
  /// A compaction round ends "still densifying" (and the next keeps its
  /// friction) when, not at rest, the porosity fell by more than
  /// densification_limit over its last densification_window seconds.
  double densification_window = 0.01;
  double densification_limit = 0.0005;  ///< a tenth of the default tolerance
};

/// Porosity against time at the checks of one settle.
class DensificationTrace {
 public:
  void clear() { samples_.clear(); }
  void add(double time, double porosity) { samples_.push_back({time, porosity}); }
  double last_porosity() const { return samples_.empty() ? 1.0 : samples_.back().porosity; }
  /// Porosity lost over the last `window` seconds (over the whole trace if
  /// it is shorter).
  double recent_drop(double window) const;

 private:
  struct Sample {
    double time, porosity;
  };
  std::vector<Sample> samples_;
};

struct StageReport {
  std::string stage;         ///< "grow", "compact 3", "restore"
  std::int64_t step = 0;     ///< step index at the end of the stage
  double time = 0.0;         ///< s
  double porosity = 0.0;
  double mean_stress = 0.0;      ///< p = tr σ / 3, Pa, compression positive
  double vertical_stress = 0.0;  ///< σ_zz of the contacts, Pa
  double top_stress = 0.0;       ///< on the top wall, Pa
  double bottom_stress = 0.0;    ///< on the bottom wall, Pa
  double unbalanced = 0.0;       ///< unbalanced force ratio
  double friction_angle = 0.0;   ///< soil–soil friction in this stage, rad
  /// grow and compact: porosity lost over the stage's last densification_window.
  double porosity_drop = 0.0;
  /// Not at rest and porosity_drop above densification_limit: the next
  /// compaction round keeps this stage's friction.
  bool still_densifying = false;
  /// How far a settling stand-in for the pipe has gone down, m (0: none or held).
  double pipe_settlement = 0.0;
  /// Its net vertical force (soil + weight) at the last step over the soil's
  /// vertical force on it: 0 when it rests on the soil below (and for a
  /// stand-in held in place, which has no net force to report).
  double pipe_unbalanced = 0.0;
};

/// Love–Weber average stress of the sphere–sphere contacts over `volume`.
Eigen::Matrix3d contact_stress(const Simulation& simulation, double volume);

/// Where the generation is, at each check of a stage (every check_interval
/// steps, and after each step of the radius growth).
struct GenerationProgress {
  /// "grow" (the radii growing), "settle" (the grown bed), "compact N",
  /// "restore": the stages of StageReport, the growth split from its settle.
  std::string stage;
  std::int64_t stage_step = 0;
  /// The most steps the stage may take: the growth's own steps, or
  /// max_settle_time over the step for a settle (one that comes to rest or to
  /// the target porosity ends sooner).
  std::int64_t stage_step_budget = 0;
  double time = 0.0;        ///< the simulation's time, s
  double porosity = 0.0;    ///< of the box (BoxScene::porosity)
  double unbalanced = 1.0;  ///< unbalanced force ratio at the last check
};

/// Runs the three stages on a simulation whose particles sit at radius_scale
/// × `final_radii` (by particle id) in `scene` (whose top wall must be a servo
/// wall). The soil–soil pair of `soil` is changed during the stages and
/// restored at the end. Calls `on_stage` after each stage and `on_progress`
/// (if given) at each check; returns all reports.
std::vector<StageReport> generate_packing(Simulation& simulation, BoxScene& scene,
                                          std::uint16_t soil,
                                          const std::vector<double>& final_radii,
                                          const GenerationSettings& settings,
                                          const std::function<void(const StageReport&)>& on_stage,
                                          const std::function<void(const GenerationProgress&)>& on_progress = {});

/// Settles until the unbalanced ratio is below the threshold (checked every
/// check_interval steps) after at least min_time and at most max_time.
/// Returns the last ratio.
double settle(Simulation& simulation, double threshold, double min_time, double max_time,
              std::int64_t check_interval);

/// As settle(), and stops as well at the first check at which
/// `done(unbalanced ratio)` holds.
double settle_until(Simulation& simulation, double threshold, double min_time, double max_time,
                    std::int64_t check_interval, const std::function<bool(double)>& done);

}  // namespace fdcosim::dem
