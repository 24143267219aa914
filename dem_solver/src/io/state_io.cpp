#include "fdcosim/dem/io/state_io.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"
#include "fdcosim/dem/engine/planar_wall.hpp"
#include "fdcosim/dem/engine/servo_wall.hpp"
#include "fdcosim/dem/engine/triangle_surface.hpp"

#include <algorithm>
#include <cstring>
#include <string>
#include <unordered_map>

namespace fdcosim::dem {

namespace {

// 2: with the monitors (/state/monitors) and the boundaries' counters; a
// file of format 1 loads with them started afresh.
constexpr std::int64_t kFormat = 2;
constexpr std::int64_t kOldestFormat = 1;

std::vector<double> flatten(const std::vector<Vec3>& values) {
  std::vector<double> flat;
  flat.reserve(3 * values.size());
  for (const Vec3& v : values) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
  return flat;
}

std::vector<Vec3> unflatten(const std::vector<double>& flat, std::size_t expected,
                            const std::string& what, const std::filesystem::path& path) {
  if (flat.size() != 3 * expected) {
    throw StateFileError(path.string() + ": " + what + " holds " + std::to_string(flat.size()) +
                         " values, expected " + std::to_string(3 * expected));
  }
  std::vector<Vec3> values(expected);
  for (std::size_t i = 0; i < expected; ++i) {
    values[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  }
  return values;
}

template <class T>
std::vector<std::uint64_t> widen(const std::vector<T>& values) {
  return std::vector<std::uint64_t>(values.begin(), values.end());
}

// Histories of a set of contacts as columns.
struct HistoryColumns {
  std::vector<std::uint64_t> keys;  // particle ids (and a second key per kind)
  std::vector<Vec3> shear, rolling;
  std::vector<double> twisting;

  void add(const ContactHistory& h) {
    shear.push_back(h.shear_force);
    rolling.push_back(h.rolling_moment);
    twisting.push_back(h.twisting_moment);
  }
  ContactHistory at(std::size_t k) const { return {shear[k], rolling[k], twisting[k]}; }

  void write(Hdf5File& file, const std::string& group, std::size_t key_columns) const {
    file.ensure_group(group);
    file.write(group + "/ids", keys, key_columns);
    file.write(group + "/shear_force", flatten(shear), 3);
    file.write(group + "/rolling_moment", flatten(rolling), 3);
    file.write(group + "/twisting_moment", twisting);
  }
  static HistoryColumns read(const Hdf5File& file, const std::string& group) {
    HistoryColumns c;
    c.keys = file.read_uint64(group + "/ids");
    c.twisting = file.read_doubles(group + "/twisting_moment");
    c.shear = unflatten(file.read_doubles(group + "/shear_force"), c.twisting.size(),
                        group + "/shear_force", file.path());
    c.rolling = unflatten(file.read_doubles(group + "/rolling_moment"), c.twisting.size(),
                          group + "/rolling_moment", file.path());
    return c;
  }
};

std::unordered_map<std::uint32_t, std::uint32_t> slot_of_id(const ParticleStore& particles) {
  std::unordered_map<std::uint32_t, std::uint32_t> map;
  map.reserve(particles.size());
  for (std::size_t i = 0; i < particles.size(); ++i) map[particles.id[i]] = std::uint32_t(i);
  return map;
}

std::uint32_t lookup(const std::unordered_map<std::uint32_t, std::uint32_t>& map, std::uint64_t id,
                     const std::filesystem::path& path) {
  const auto found = map.find(static_cast<std::uint32_t>(id));
  if (found == map.end()) {
    throw StateFileError(path.string() + ": history refers to particle id " + std::to_string(id) +
                         " which is not in the state");
  }
  return found->second;
}

void write_energy(Hdf5File& file, const EnergyLedger& e) {
  file.write("/state/energy", std::vector<double>{
                                  e.kinetic_translational, e.kinetic_rotational, e.elastic_normal,
                                  e.elastic_tangential, e.elastic_rolling, e.friction_dissipated,
                                  e.rolling_dissipated, e.damping_dissipated, e.gravity_work,
                                  e.boundary_work, e.initial});
}

EnergyLedger read_energy(const Hdf5File& file) {
  const std::vector<double> v = file.read_doubles("/state/energy");
  if (v.size() != 11) throw StateFileError(file.path().string() + ": /state/energy must hold 11 values");
  EnergyLedger e;
  e.kinetic_translational = v[0];
  e.kinetic_rotational = v[1];
  e.elastic_normal = v[2];
  e.elastic_tangential = v[3];
  e.elastic_rolling = v[4];
  e.friction_dissipated = v[5];
  e.rolling_dissipated = v[6];
  e.damping_dissipated = v[7];
  e.gravity_work = v[8];
  e.boundary_work = v[9];
  e.initial = v[10];
  return e;
}

// ---- boundaries -----------------------------------------------------------

// A boundary's contact histories keyed by grain id (a distributed run's
// gathered from every rank): what the file holds of them.
struct IdHistory {
  std::uint64_t id;
  std::uint32_t feature;
  ContactHistory history;
  Vec3 normal;
};

std::vector<IdHistory> histories_by_id(const Boundary& boundary, const ParticleStore& particles) {
  std::vector<BoundaryHistoryEntry> entries;
  boundary.collect_history(entries);
  std::vector<IdHistory> out;
  out.reserve(entries.size());
  for (const auto& e : entries) out.push_back({particles.id[e.slot], e.feature, e.history, e.normal});
  return out;
}

void save_planar(Hdf5File& file, const std::string& group, PlanarWall& wall, const std::vector<IdHistory>& histories) {
  file.write(group + "/point", std::vector<double>{wall.point().x(), wall.point().y(), wall.point().z()});
  file.write(group + "/velocity",
             std::vector<double>{wall.velocity().x(), wall.velocity().y(), wall.velocity().z()});
  HistoryColumns columns;  // the active ones: what a rebuild carries over (collect_history)
  for (const IdHistory& h : histories) {
    columns.keys.push_back(h.id);
    columns.add(h.history);
  }
  columns.write(file, group + "/history", 1);
}

void load_planar(const Hdf5File& file, const std::string& group, PlanarWall& wall) {
  const std::vector<double> point = file.read_doubles(group + "/point");
  const std::vector<double> velocity = file.read_doubles(group + "/velocity");
  wall.set_point(Vec3(point.at(0), point.at(1), point.at(2)));
  wall.set_velocity(Vec3(velocity.at(0), velocity.at(1), velocity.at(2)));
}

// A distributed run: a rank takes the histories of its own grains (slots
// below n_owned) and leaves the others' to their ranks.
bool elsewhere(const std::unordered_map<std::uint32_t, std::uint32_t>& slots, std::uint64_t id, std::size_t n_owned,
               bool distributed) {
  if (!distributed) return false;
  const auto found = slots.find(static_cast<std::uint32_t>(id));
  return found == slots.end() || found->second >= n_owned;
}

void load_planar_history(const Hdf5File& file, const std::string& group, PlanarWall& wall,
                         const std::unordered_map<std::uint32_t, std::uint32_t>& slots, std::size_t n_owned,
                         bool distributed) {
  const HistoryColumns columns = HistoryColumns::read(file, group + "/history");
  const auto& candidates = wall.candidates();
  auto& history = wall.candidate_history();
  for (std::size_t k = 0; k < columns.keys.size(); ++k) {
    if (elsewhere(slots, columns.keys[k], n_owned, distributed)) continue;
    const std::uint32_t slot = lookup(slots, columns.keys[k], file.path());
    const auto it = std::lower_bound(candidates.begin(), candidates.end(), slot);
    if (it == candidates.end() || *it != slot) {
      throw StateFileError(file.path().string() + ": " + group + ": particle " +
                           std::to_string(columns.keys[k]) + " touches the wall but is no candidate");
    }
    history[std::size_t(it - candidates.begin())] = columns.at(k);
  }
}

void save_servo(Hdf5File& file, const std::string& group, ServoWall& wall) {
  file.set_attribute(group, "mode", std::int64_t(wall.mode() == ServoWall::Mode::stress ? 0 : 1));
  file.set_attribute(group, "follow_contacts", std::int64_t(wall.settings().follow_contacts ? 1 : 0));
  file.write(group + "/servo", std::vector<double>{wall.settings().target_stress, wall.settings().gain,
                                                   wall.settings().max_speed, wall.area(),
                                                   wall.speed()});
  if (const WallMembrane* nodes = wall.membrane()) {
    file.write(group + "/membrane_offsets", nodes->offsets());
    file.write(group + "/membrane_speeds", nodes->speeds());
  }
}

void load_servo(const Hdf5File& file, const std::string& group, ServoWall& wall) {
  const std::vector<double> v = file.read_doubles(group + "/servo");
  if (v.size() != 5) throw StateFileError(file.path().string() + ": " + group + "/servo must hold 5 values");
  StressServoSettings settings;
  settings.target_stress = v[0];
  settings.gain = v[1];
  settings.max_speed = v[2];
  settings.follow_contacts =  // absent from the files of earlier versions, whose plates did not follow
      file.has_attribute(group, "follow_contacts") && file.attribute_int64(group, "follow_contacts") == 1;
  wall.set_area(v[3]);
  const auto mode = file.attribute_int64(group, "mode") == 0 ? ServoWall::Mode::stress
                                                              : ServoWall::Mode::speed;
  wall.restore(mode, v[4], settings);
  if (WallMembrane* nodes = wall.membrane()) {
    if (!file.exists(group + "/membrane_offsets")) {
      throw StateFileError(file.path().string() + ": " + group +
                           " is a rigid wall in the file but a flexible one in the case (dem.box.top_wall)");
    }
    try {
      nodes->restore(file.read_doubles(group + "/membrane_offsets"), file.read_doubles(group + "/membrane_speeds"));
    } catch (const std::invalid_argument& e) {
      throw StateFileError(file.path().string() + ": " + group + ": " + e.what() +
                           " (dem.box.top_node_spacing differs from the saved run)");
    }
  }
}

void save_surface(Hdf5File& file, const std::string& group, TriangleSurface& surface,
                  const std::vector<IdHistory>& histories) {
  file.write(group + "/vertex_positions", flatten(surface.positions()), 3);
  file.write(group + "/vertex_velocities", flatten(surface.velocities()), 3);
  HistoryColumns columns;
  std::vector<Vec3> normals;
  for (const IdHistory& h : histories) {
    columns.keys.push_back(h.id);
    columns.keys.push_back(h.feature);  // the triangle of the last step
    columns.add(h.history);
    normals.push_back(h.normal);
  }
  columns.write(file, group + "/history", 2);
  file.write(group + "/history/normal", flatten(normals), 3);
}

void load_surface_vertices(const Hdf5File& file, const std::string& group, TriangleSurface& surface) {
  const std::size_t n = surface.n_vertices();
  surface.set_vertices(unflatten(file.read_doubles(group + "/vertex_positions"), n,
                                 group + "/vertex_positions", file.path()),
                       unflatten(file.read_doubles(group + "/vertex_velocities"), n,
                                 group + "/vertex_velocities", file.path()));
}

void load_surface_history(const Hdf5File& file, const std::string& group, TriangleSurface& surface,
                          const std::unordered_map<std::uint32_t, std::uint32_t>& slots, std::size_t n_owned,
                          bool distributed) {
  const HistoryColumns columns = HistoryColumns::read(file, group + "/history");
  const std::vector<Vec3> normals = unflatten(file.read_doubles(group + "/history/normal"),
                                              columns.twisting.size(), group + "/history/normal",
                                              file.path());
  auto& entries = surface.history().entries();
  entries.clear();
  for (std::size_t k = 0; k < normals.size(); ++k) {
    if (elsewhere(slots, columns.keys[2 * k], n_owned, distributed)) continue;
    SurfaceContactState state;
    state.history = columns.at(k);
    state.normal = normals[k];
    state.triangle = static_cast<std::uint32_t>(columns.keys[2 * k + 1]);
    entries.push_back({lookup(slots, columns.keys[2 * k], file.path()), 0u, state});
  }
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.slot < b.slot; });
}

// What the guards and the energy bookkeeping carry across steps.
void write_monitors(Hdf5File& file, const Simulation::MonitorState& m) {
  const std::string group = "/state/monitors";
  file.ensure_group(group);
  const Simulation::OverlapRecord& seen = m.largest_overlap_seen;
  file.write(group + "/largest_overlap_seen",
             std::vector<double>{seen.overlap.ratio, seen.overlap.overlap, seen.time});
  file.write(group + "/largest_overlap_seen_ids", std::vector<std::uint64_t>{seen.overlap.id1, seen.overlap.id2});
  file.set_attribute(group, "largest_overlap_seen_step", seen.step);
  file.set_attribute(group, "overlap_warned", std::int64_t(m.overlap_warned ? 1 : 0));
  file.set_attribute(group, "absolute_work", m.absolute_work);
  file.set_attribute(group, "energy_initial_pending", std::int64_t(m.energy_initial_pending ? 1 : 0));
}

Simulation::MonitorState read_monitors(const Hdf5File& file) {
  const std::string group = "/state/monitors";
  Simulation::MonitorState m;
  const std::vector<double> seen = file.read_doubles(group + "/largest_overlap_seen");
  const std::vector<std::uint64_t> ids = file.read_uint64(group + "/largest_overlap_seen_ids");
  if (seen.size() != 3 || ids.size() != 2) {
    throw StateFileError(file.path().string() + ": " + group + "/largest_overlap_seen must hold 3 values and " +
                         group + "/largest_overlap_seen_ids 2, found " + std::to_string(seen.size()) + " and " +
                         std::to_string(ids.size()));
  }
  m.largest_overlap_seen.overlap = {seen[0], seen[1], ids[0], ids[1]};
  m.largest_overlap_seen.time = seen[2];
  m.largest_overlap_seen.step = file.attribute_int64(group, "largest_overlap_seen_step");
  m.overlap_warned = file.attribute_int64(group, "overlap_warned") == 1;
  m.absolute_work = file.attribute_double(group, "absolute_work");
  m.energy_initial_pending = file.attribute_int64(group, "energy_initial_pending") == 1;
  return m;
}

// A boundary's counts kept over the run (tunnelled grains, the interface's
// work on the grains): the run's outputs and its tunnelling guard read them.
// A distributed run's are the ranks' sums and the events of all of them.
struct BoundaryCounters {
  std::uint64_t n_tunnelled = 0;
  std::string first_tunnelling;
  double work_on_particles = 0.0;
  std::vector<TunnelEvent> events;
};

BoundaryCounters counters_of(Boundary& boundary) {
  BoundaryCounters c;
  c.n_tunnelled = boundary.n_tunnelled();
  c.first_tunnelling = boundary.first_tunnelling();
  if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary)) {
    c.work_on_particles = surface->work_on_particles();
    c.events = surface->tunnel_events();
  }
  return c;
}

void save_counters(Hdf5File& file, const std::string& group, Boundary& boundary, const BoundaryCounters& c) {
  if (dynamic_cast<PlanarWall*>(&boundary) != nullptr) {
    file.set_attribute(group, "n_tunnelled", c.n_tunnelled);
    file.set_attribute(group, "first_tunnelling", c.first_tunnelling);
  }
  if (dynamic_cast<TriangleSurface*>(&boundary) != nullptr) {
    file.set_attribute(group, "work_on_particles", c.work_on_particles);
    file.set_attribute(group, "n_tunnel_events", c.n_tunnelled);
    std::vector<std::uint64_t> events;  // particle id, triangle, step
    for (const TunnelEvent& e : c.events) events.insert(events.end(), {e.particle_id, e.triangle, std::uint64_t(e.step)});
    file.write(group + "/tunnel_events", events, 3);
  }
}

// A distributed run: the counts and events on rank 0 (the ranks sum them),
// the work on the grains (the whole run's) on every rank.
void load_counters(const Hdf5File& file, const std::string& group, Boundary& boundary, bool counting_rank) {
  if (!counting_rank) {
    if (auto* wall = dynamic_cast<PlanarWall*>(&boundary)) wall->restore_tunnelling(0, "");
    if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary))
      surface->restore_counters(file.attribute_double(group, "work_on_particles"), 0, {});
    return;
  }
  if (auto* wall = dynamic_cast<PlanarWall*>(&boundary)) {
    wall->restore_tunnelling(std::size_t(file.attribute_uint64(group, "n_tunnelled")),
                             file.attribute_text(group, "first_tunnelling"));
  }
  if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary)) {
    const std::vector<std::uint64_t> flat = file.read_uint64(group + "/tunnel_events");
    if (flat.size() % 3 != 0) {
      throw StateFileError(file.path().string() + ": " + group + "/tunnel_events holds " +
                           std::to_string(flat.size()) + " values, expected 3 per event");
    }
    std::vector<TunnelEvent> events;
    for (std::size_t k = 0; k < flat.size(); k += 3)
      events.push_back({std::uint32_t(flat[k]), std::uint32_t(flat[k + 1]), std::int64_t(flat[k + 2])});
    surface->restore_counters(file.attribute_double(group, "work_on_particles"),
                              std::size_t(file.attribute_uint64(group, "n_tunnel_events")), std::move(events));
  }
}

std::string boundary_group(std::size_t k) { return "/state/boundaries/" + std::to_string(k); }

const char* kind_of(Boundary& boundary) {
  if (dynamic_cast<ServoWall*>(&boundary) != nullptr) return "servo_wall";
  if (dynamic_cast<PlanarWall*>(&boundary) != nullptr) return "planar_wall";
  if (dynamic_cast<TriangleSurface*>(&boundary) != nullptr) return "triangle_surface";
  return "other";
}

}  // namespace

namespace {

// The file: `grains` holds the particles and their pair histories (the run
// itself, or a distributed run gathered on rank 0), `scene` the boundaries
// (their geometry is the same on every rank), `histories` and `counters`
// theirs, by boundary.
// `by_id`: the grains in the order of their ids (a distributed run's file,
// the same whatever the rank count), else in their slots' order (a run's
// own, from which a restart rebuilds the same neighbour list).
void write_state(const std::filesystem::path& path, Simulation& grains, Simulation& scene,
                 const std::vector<std::vector<IdHistory>>& histories, const std::vector<BoundaryCounters>& counters,
                 bool by_id) {
  Hdf5File file(path, Hdf5File::Mode::create);
  ParticleStore ordered;
  if (by_id) {
    ordered = grains.particles();
    std::vector<std::uint32_t> order(ordered.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return ordered.id[x] < ordered.id[y]; });
    ordered.permute(order);
  }
  const ParticleStore& p = by_id ? ordered : grains.particles();
  file.ensure_group("/state/particles");
  file.set_attribute("/state", "format", kFormat);
  file.set_attribute("/state", "time", scene.time());
  file.set_attribute("/state", "step", std::int64_t(scene.step_index()));
  file.set_attribute("/state", "dt", scene.timestep());
  file.write("/state/particles/position", flatten(p.position), 3);
  file.write("/state/particles/velocity", flatten(p.velocity), 3);
  file.write("/state/particles/angular_velocity", flatten(p.angular_velocity), 3);
  file.write("/state/particles/radius", p.radius);
  file.write("/state/particles/inverse_mass", p.inverse_mass);
  file.write("/state/particles/inverse_inertia", p.inverse_inertia);
  file.write("/state/particles/material", widen(p.material));
  file.write("/state/particles/id", widen(p.id));

  // Sphere–sphere histories, the active ones (those a rebuild carries over).
  const PairList& pairs = grains.pair_list();
  const ParticleStore& in_slots = grains.particles();
  HistoryColumns columns;
  for (std::size_t i = 0; i + 1 < pairs.row_start.size(); ++i) {
    for (std::uint32_t k = pairs.row_start[i]; k < pairs.row_start[i + 1]; ++k) {
      if (!pairs.history[k].active()) continue;
      columns.keys.push_back(in_slots.id[i]);
      columns.keys.push_back(in_slots.id[pairs.partner[k]]);
      columns.add(pairs.history[k]);
    }
  }
  columns.write(file, "/state/pairs", 2);

  file.ensure_group("/state/boundaries");
  file.set_attribute("/state/boundaries", "count", std::int64_t(scene.n_boundaries()));
  for (std::size_t b = 0; b < scene.n_boundaries(); ++b) {
    Boundary& boundary = scene.boundary(b);
    const std::string group = boundary_group(b);
    file.ensure_group(group);
    file.set_attribute(group, "name", boundary.name());
    file.set_attribute(group, "kind", std::string(kind_of(boundary)));
    if (auto* servo = dynamic_cast<ServoWall*>(&boundary)) save_servo(file, group, *servo);
    if (auto* wall = dynamic_cast<PlanarWall*>(&boundary)) save_planar(file, group, *wall, histories[b]);
    if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary)) save_surface(file, group, *surface, histories[b]);
    save_counters(file, group, boundary, counters[b]);
  }
  write_energy(file, scene.energy());
  write_monitors(file, scene.monitor_state());
}

// A distributed run: the grains gathered on rank 0, the boundaries'
// histories and counters of every rank; rank 0 writes (collective).
void save_distributed_state(Simulation& simulation, const std::filesystem::path& path) {
  Communicator& comm = Communicator::world();
  const std::unique_ptr<Simulation> whole = simulation.gather_on_root();
  std::vector<char> mine;
  for (std::size_t b = 0; b < simulation.n_boundaries(); ++b)
    for (const IdHistory& h : histories_by_id(simulation.boundary(b), simulation.particles())) {
      const std::uint64_t boundary = b;
      const std::size_t at = mine.size();
      mine.resize(at + sizeof boundary + sizeof h);
      std::memcpy(mine.data() + at, &boundary, sizeof boundary);
      std::memcpy(static_cast<void*>(mine.data() + at + sizeof boundary), &h, sizeof h);
    }
  const auto parts = comm.gather(mine, 0);
  std::vector<BoundaryCounters> counters;
  for (std::size_t b = 0; b < simulation.n_boundaries(); ++b) {
    BoundaryCounters c = counters_of(simulation.boundary(b));
    c.n_tunnelled = comm.sum(c.n_tunnelled);
    // the first tunnelling and the events kept: rank 0's, then the others' in rank order
    std::vector<char> text(c.first_tunnelling.begin(), c.first_tunnelling.end());
    std::vector<char> events(c.events.size() * sizeof(TunnelEvent));
    if (!c.events.empty()) std::memcpy(events.data(), c.events.data(), events.size());
    const auto texts = comm.gather(text, 0);
    const auto all_events = comm.gather(events, 0);
    if (comm.rank() == 0) {
      c.first_tunnelling.clear();
      for (const auto& t : texts)
        if (c.first_tunnelling.empty() && !t.empty()) c.first_tunnelling.assign(t.begin(), t.end());
      c.events.clear();
      for (const auto& e : all_events) {
        const std::size_t n = e.size() / sizeof(TunnelEvent), first = c.events.size();
        c.events.resize(first + n);
        if (n > 0) std::memcpy(static_cast<void*>(c.events.data() + first), e.data(), e.size());
      }
    }
    counters.push_back(std::move(c));
  }
  std::string error;
  if (comm.rank() == 0) {
    std::vector<std::vector<IdHistory>> histories(simulation.n_boundaries());
    const std::size_t record = sizeof(std::uint64_t) + sizeof(IdHistory);
    for (const auto& part : parts)
      for (std::size_t at = 0; at + record <= part.size(); at += record) {
        std::uint64_t boundary;
        IdHistory h;
        std::memcpy(&boundary, part.data() + at, sizeof boundary);
        std::memcpy(static_cast<void*>(&h), part.data() + at + sizeof boundary, sizeof h);
        histories.at(boundary).push_back(h);
      }
    for (auto& list : histories)  // the order of the ids: the same file whatever the rank count
      std::sort(list.begin(), list.end(), [](const IdHistory& x, const IdHistory& y) {
        return x.id != y.id ? x.id < y.id : x.feature < y.feature;
      });
    try {
      write_state(path, *whole, simulation, histories, counters, true);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  comm.throw_together(error);  // a failed write (a full disk) stops every rank; else the file is complete
}

}  // namespace

void save_state(Simulation& simulation, const std::filesystem::path& path) {
  if (simulation.distributed()) {
    save_distributed_state(simulation, path);
  } else {
    std::vector<std::vector<IdHistory>> histories;
    std::vector<BoundaryCounters> counters;
    for (std::size_t b = 0; b < simulation.n_boundaries(); ++b) {
      histories.push_back(histories_by_id(simulation.boundary(b), simulation.particles()));
      counters.push_back(counters_of(simulation.boundary(b)));
    }
    write_state(path, simulation, simulation, histories, counters, false);
  }
  simulation.particles_changed();  // see the header: both runs rebuild now
}

void load_state(Simulation& simulation, const std::filesystem::path& path) {
  const Hdf5File file(path, Hdf5File::Mode::read);
  const std::int64_t format = file.attribute_int64("/state", "format");
  if (format < kOldestFormat || format > kFormat) {
    throw StateFileError(path.string() + ": /state@format is " + std::to_string(format) + ", this program reads " +
                         std::to_string(kOldestFormat) + " to " + std::to_string(kFormat));
  }
  const auto n_boundaries = std::size_t(file.attribute_int64("/state/boundaries", "count"));
  if (n_boundaries != simulation.n_boundaries()) {
    throw StateFileError(path.string() + ": the state has " + std::to_string(n_boundaries) +
                         " boundaries, the scene " + std::to_string(simulation.n_boundaries()));
  }
  for (std::size_t b = 0; b < n_boundaries; ++b) {
    const std::string group = boundary_group(b);
    Boundary& boundary = simulation.boundary(b);
    const std::string name = file.attribute_text(group, "name");
    const std::string kind = file.attribute_text(group, "kind");
    if (name != boundary.name() || kind != kind_of(boundary)) {
      throw StateFileError(path.string() + ": boundary " + std::to_string(b) + " is " + kind + " '" +
                           name + "' in the state but " + kind_of(boundary) + " '" +
                           boundary.name() + "' in the scene");
    }
  }

  ParticleStore& p = simulation.particles();
  const std::vector<double> radius = file.read_doubles("/state/particles/radius");
  const std::size_t n = radius.size();
  p.position = unflatten(file.read_doubles("/state/particles/position"), n, "position", path);
  p.velocity = unflatten(file.read_doubles("/state/particles/velocity"), n, "velocity", path);
  p.angular_velocity = unflatten(file.read_doubles("/state/particles/angular_velocity"), n,
                                 "angular_velocity", path);
  p.radius = radius;
  p.inverse_mass = file.read_doubles("/state/particles/inverse_mass");
  p.inverse_inertia = file.read_doubles("/state/particles/inverse_inertia");
  const std::vector<std::uint64_t> material = file.read_uint64("/state/particles/material");
  const std::vector<std::uint64_t> id = file.read_uint64("/state/particles/id");
  if (p.inverse_mass.size() != n || p.inverse_inertia.size() != n || material.size() != n ||
      id.size() != n) {
    throw StateFileError(path.string() + ": particle arrays of different lengths");
  }
  p.material.assign(material.begin(), material.end());
  for (std::uint16_t m : p.material) {
    if (m >= simulation.materials().size()) {
      throw StateFileError(path.string() + ": particle material " + std::to_string(m) +
                           " is not in the scene's material table");
    }
  }
  p.id.assign(id.begin(), id.end());
  p.force.assign(n, Vec3::Zero());
  p.torque.assign(n, Vec3::Zero());
  simulation.set_timestep(file.attribute_double("/state", "dt"));
  simulation.set_clock(file.attribute_double("/state", "time"), file.attribute_int64("/state", "step"));
  // A distributed run: every rank read the whole state and keeps its own grains.
  const bool distributed = simulation.distributed();
  if (distributed) simulation.distribute_whole_scene();

  // Boundaries' geometry first (the rebuild picks candidates from it).
  for (std::size_t b = 0; b < n_boundaries; ++b) {
    const std::string group = boundary_group(b);
    Boundary& boundary = simulation.boundary(b);
    if (auto* wall = dynamic_cast<PlanarWall*>(&boundary)) load_planar(file, group, *wall);
    if (auto* servo = dynamic_cast<ServoWall*>(&boundary)) load_servo(file, group, *servo);
    if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary)) {
      load_surface_vertices(file, group, *surface);
    }
  }
  simulation.rebuild_now();

  const auto slots = slot_of_id(p);
  const std::size_t n_owned = simulation.n_owned();
  const HistoryColumns pairs_saved = HistoryColumns::read(file, "/state/pairs");
  PairList& pairs = simulation.pair_list();
  for (std::size_t k = 0; k < pairs_saved.twisting.size(); ++k) {
    if (distributed && elsewhere(slots, pairs_saved.keys[2 * k], n_owned, true) &&
        elsewhere(slots, pairs_saved.keys[2 * k + 1], n_owned, true))
      continue;  // neither grain is this rank's
    std::uint32_t a = lookup(slots, pairs_saved.keys[2 * k], path);
    std::uint32_t b = lookup(slots, pairs_saved.keys[2 * k + 1], path);
    ContactHistory history = pairs_saved.at(k);
    if (a > b) {  // the rebuild may have swapped the pair's order
      std::swap(a, b);
      history = history.reversed();
    }
    const auto begin = pairs.partner.begin() + pairs.row_start[a];
    const auto end = pairs.partner.begin() + pairs.row_start[a + 1];
    const auto found = std::lower_bound(begin, end, b);
    if (found == end || *found != b) {
      throw StateFileError(path.string() + ": contact of particles " +
                           std::to_string(pairs_saved.keys[2 * k]) + " and " +
                           std::to_string(pairs_saved.keys[2 * k + 1]) +
                           " is not in the rebuilt neighbour list");
    }
    // A saved history is a touching pair's (the history ends when the pair
    // separates): mark it touching, or a pair that separates in the first
    // step after the load would keep its history and not release its energy.
    const std::size_t index = std::size_t(found - pairs.partner.begin());
    pairs.history[index] = history;
    pairs.touching[index] = 1;
  }
  for (std::size_t b = 0; b < n_boundaries; ++b) {
    const std::string group = boundary_group(b);
    Boundary& boundary = simulation.boundary(b);
    if (auto* wall = dynamic_cast<PlanarWall*>(&boundary))
      load_planar_history(file, group, *wall, slots, n_owned, distributed);
    if (auto* surface = dynamic_cast<TriangleSurface*>(&boundary)) {
      load_surface_history(file, group, *surface, slots, n_owned, distributed);
    }
    if (format >= 2) load_counters(file, group, boundary, !distributed || Communicator::world().rank() == 0);
  }
  simulation.restore_energy(read_energy(file));
  if (format >= 2) simulation.restore_monitor_state(read_monitors(file));
}

}  // namespace fdcosim::dem
