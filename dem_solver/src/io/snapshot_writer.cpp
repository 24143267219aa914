// SnapshotWriter (output.hpp): particle snapshots with their displacement
// field and contact network, and the XDMF that ParaView opens (paper
// Figures 15-16).
#include "fdcosim/dem/io/output.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <stdexcept>

namespace fdcosim::dem {

namespace {

std::vector<double> flatten(const std::vector<Vec3>& values) {
  std::vector<double> flat;
  flat.reserve(3 * values.size());
  for (const Vec3& v : values) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
  return flat;
}

enum class NumberType { real, integer };

std::string data_item(const std::string& file, const std::string& dataset, std::size_t rows,
                      std::size_t columns, NumberType type = NumberType::real) {
  std::string dims = std::to_string(rows) + (columns > 1 ? " " + std::to_string(columns) : "");
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" +
         (type == NumberType::integer ? "UInt" : "Float") + "\" Precision=\"8\" Format=\"HDF\">" + file + ":" +
         dataset + "</DataItem>";
}

std::string attribute(const std::string& name, const std::string& centre, const std::string& file,
                      const std::string& dataset, std::size_t rows, std::size_t columns,
                      NumberType type = NumberType::real) {
  return "     <Attribute Name=\"" + name + "\" AttributeType=\"" + (columns == 3 ? "Vector" : "Scalar") +
         "\" Center=\"" + centre + "\">" + data_item(file, dataset, rows, columns, type) + "</Attribute>\n";
}

// The contact network of paper Figure 16: one row per touching sphere pair,
// with the slots (rows of /particles in the same file) that the XDMF
// Polyline topology joins, so ParaView draws a line between the two centres.
std::size_t write_contact_network(Hdf5File& file, const Simulation& simulation) {
  const ParticleStore& p = simulation.particles();
  std::vector<std::uint64_t> ids, slots;
  std::vector<double> normals, overlaps, normal_forces, shear_forces, shear_magnitudes, centres;
  simulation.for_each_pair_contact([&](const PairContact& c) {
    ids.insert(ids.end(), {p.id[c.slot1], p.id[c.slot2]});
    slots.insert(slots.end(), {c.slot1, c.slot2});
    normals.insert(normals.end(), {c.normal.x(), c.normal.y(), c.normal.z()});
    overlaps.push_back(c.overlap);
    normal_forces.push_back(c.normal_force);
    shear_forces.insert(shear_forces.end(), {c.shear_force.x(), c.shear_force.y(), c.shear_force.z()});
    shear_magnitudes.push_back(c.shear_force.norm());
    const Vec3 centre = 0.5 * (p.position[c.slot1] + p.position[c.slot2]);
    centres.insert(centres.end(), {centre.x(), centre.y(), centre.z()});
  });
  file.ensure_group("/contacts");
  file.write("/contacts/ids", ids, 2);
  file.write("/contacts/slots", slots, 2);
  file.write("/contacts/normal", normals, 3);
  file.write("/contacts/overlap", overlaps);
  file.write("/contacts/normal_force", normal_forces);
  file.write("/contacts/shear_force", shear_forces, 3);
  file.write("/contacts/shear_force_magnitude", shear_magnitudes);
  file.write("/contacts/branch_centre", centres, 3);
  return overlaps.size();
}

// The pipe surface as the DEM sees it at that time: where the grains are
// drawn against in ParaView and the report.
void write_interface(Hdf5File& file, const TriangleSurface& interface) {
  std::vector<std::uint64_t> triangles;
  triangles.reserve(3 * interface.n_triangles());
  for (const auto& t : interface.triangles()) triangles.insert(triangles.end(), {t[0], t[1], t[2]});
  file.ensure_group("/interface");
  file.write("/interface/position", flatten(interface.positions()), 3);
  file.write("/interface/triangles", triangles, 3);
  file.write("/interface/force", flatten(interface.vertex_forces()), 3);
}

}  // namespace

SnapshotWriter::SnapshotWriter(const std::filesystem::path& directory)
    : directory_(directory), xdmf_(directory / "particles.xdmf") {
  std::filesystem::create_directories(directory_);
}

void SnapshotWriter::resume(std::vector<Frame> frames, std::unordered_map<std::uint32_t, Vec3> first_positions) {
  for (const Frame& f : frames) {
    if (!std::filesystem::exists(directory_ / f.file)) {
      throw std::runtime_error((directory_ / f.file).string() +
                               ": a snapshot written before the checkpoint is missing from the output folder");
    }
  }
  // The frames of the interrupted run past the checkpoint: particles_NNNNNN.h5
  // with NNNNNN at or past the frames kept (write() names them by count).
  for (const auto& entry : std::filesystem::directory_iterator(directory_)) {
    const std::string name = entry.path().filename().string();
    const std::string prefix = "particles_", suffix = ".h5";
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stoull(digits) >= frames.size()) std::filesystem::remove(entry.path());
  }
  frames_ = std::move(frames);
  first_position_ = std::move(first_positions);
  write_xdmf();
}

std::vector<double> SnapshotWriter::displacements(const ParticleStore& p) {
  // Slots are re-sorted at every neighbour-list rebuild: match by id.
  if (frames_.empty()) {
    first_position_.clear();
    for (std::size_t i = 0; i < p.size(); ++i) first_position_[p.id[i]] = p.position[i];
  }
  std::vector<double> flat;
  flat.reserve(3 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto first = first_position_.find(p.id[i]);
    const Vec3 u = first == first_position_.end() ? Vec3::Constant(std::numeric_limits<double>::quiet_NaN())
                                                  : Vec3(p.position[i] - first->second);
    flat.insert(flat.end(), {u.x(), u.y(), u.z()});
  }
  return flat;
}

std::filesystem::path SnapshotWriter::write(const Simulation& simulation, const SnapshotLabel& label,
                                            const TriangleSurface* interface) {
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06zu.h5", frames_.size());
  const std::filesystem::path path = directory_ / name;
  const ParticleStore& p = simulation.particles();
  std::size_t n_contacts = 0;
  {
    Hdf5File file(path, Hdf5File::Mode::create);
    file.ensure_group("/particles");
    file.set_attribute("/particles", "time", simulation.time());
    file.set_attribute("/particles", "step", std::int64_t(simulation.step_index()));
    if (!label.reason.empty()) file.set_attribute("/particles", "reason", label.reason);
    if (!std::isnan(label.leading_end_displacement)) {
      file.set_attribute("/particles", "leading_end_displacement", label.leading_end_displacement);
    }
    file.write("/particles/position", flatten(p.position), 3);
    file.write("/particles/velocity", flatten(p.velocity), 3);
    file.write("/particles/angular_velocity", flatten(p.angular_velocity), 3);
    file.write("/particles/radius", p.radius);
    file.write("/particles/id", std::vector<std::uint64_t>(p.id.begin(), p.id.end()));
    file.write("/particles/displacement", displacements(p), 3);
    n_contacts = write_contact_network(file, simulation);
    if (interface != nullptr) write_interface(file, *interface);
  }
  frames_.push_back({name, simulation.time(), p.size(), n_contacts, interface ? interface->n_vertices() : 0,
                     interface ? interface->n_triangles() : 0});
  write_xdmf();
  return path;
}

void SnapshotWriter::write_xdmf() const {
  // Written to a temporary file and renamed: a reader never sees half a file.
  const std::filesystem::path temporary = xdmf_.string() + ".tmp";
  {
    std::ofstream out(temporary);
    out << std::setprecision(17);
    out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
           "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const Frame& f : frames_) {
      const std::size_t n = f.n_particles;
      const std::string geometry =
          "     <Geometry GeometryType=\"XYZ\">" + data_item(f.file, "/particles/position", n, 3) + "</Geometry>\n";
      out << "   <Grid Name=\"" << f.file << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
          << "    <Time Value=\"" << f.time << "\"/>\n"
          << "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
          << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
          << geometry << attribute("radius", "Node", f.file, "/particles/radius", n, 1)
          << attribute("velocity", "Node", f.file, "/particles/velocity", n, 3)
          << attribute("angular_velocity", "Node", f.file, "/particles/angular_velocity", n, 3)
          << attribute("displacement", "Node", f.file, "/particles/displacement", n, 3)
          << attribute("id", "Node", f.file, "/particles/id", n, 1, NumberType::integer) << "    </Grid>\n";
      // A frame without contacts has no network grid: an empty topology is
      // not a grid every XDMF reader accepts.
      if (f.n_contacts > 0) {
        const std::size_t k = f.n_contacts;
        out << "    <Grid Name=\"contacts\" GridType=\"Uniform\">\n"
            << "     <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << k << "\">"
            << data_item(f.file, "/contacts/slots", k, 2, NumberType::integer) << "</Topology>\n"
            << geometry << attribute("normal_force", "Cell", f.file, "/contacts/normal_force", k, 1)
            << attribute("shear_force_magnitude", "Cell", f.file, "/contacts/shear_force_magnitude", k, 1)
            << attribute("shear_force", "Cell", f.file, "/contacts/shear_force", k, 3) << "    </Grid>\n";
      }
      if (f.n_interface_triangles > 0) {
        const std::size_t v = f.n_interface_vertices, t = f.n_interface_triangles;
        out << "    <Grid Name=\"interface\" GridType=\"Uniform\">\n"
            << "     <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << t << "\">"
            << data_item(f.file, "/interface/triangles", t, 3, NumberType::integer) << "</Topology>\n"
            << "     <Geometry GeometryType=\"XYZ\">" << data_item(f.file, "/interface/position", v, 3)
            << "</Geometry>\n"
            << attribute("force", "Node", f.file, "/interface/force", v, 3) << "    </Grid>\n";
      }
      out << "   </Grid>\n";
    }
    out << "  </Grid>\n </Domain>\n</Xdmf>\n";
    if (!out) throw std::runtime_error(temporary.string() + ": write failed");
  }
  std::filesystem::rename(temporary, xdmf_);
}

}  // namespace fdcosim::dem
