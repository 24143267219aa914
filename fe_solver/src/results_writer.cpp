#include "h5_file.hpp"

#include <fdcosim/fe/results_writer.hpp>

#include <cstdio>
#include <limits>
#include <stdexcept>
#include <fstream>

namespace fdcosim::fe {
namespace {

std::string snapshot_name(std::size_t index) {
  char name[24];
  std::snprintf(name, sizeof name, "%04zu", index);
  return name;
}

}  // namespace

ResultsWriter::ResultsWriter(const std::filesystem::path& directory, const PipeModel& model)
    : model_(model), directory_(directory), h5_path_(directory / "fe.h5") {
  std::filesystem::create_directories(directory);
  file_ = std::make_unique<H5File>(h5_path_);
  file_->write("/mesh/points", model.reference_positions, {model.n_nodes, 3});
  std::vector<std::int64_t> hexahedra(model.element_corners.begin(), model.element_corners.end());
  file_->write("/mesh/hexahedra", hexahedra, {model.n_elements, 8});
  std::vector<std::int64_t> ids(model.interface.nodes.begin(), model.interface.nodes.end());
  file_->write("/interface/node_ids", ids);
  std::vector<std::int64_t> quads;
  for (const auto& quad : model.interface.quads) quads.insert(quads.end(), quad.begin(), quad.end());
  file_->write("/interface/quads", quads, {model.interface.quads.size(), 4});
  run_attribute("length", model.geometry.length);
  run_attribute("outside_diameter", model.geometry.outside_diameter);
  run_attribute("wall_thickness", model.geometry.wall_thickness);
  run_attribute("cross_section_area", model.cross_section_area);
  run_attribute("outer_perimeter", model.outer_perimeter);
  file_->flush();
}

ResultsWriter::ResultsWriter(const std::filesystem::path& directory, const PipeModel& model, const State& continued)
    : model_(model),
      directory_(directory),
      h5_path_(directory / "fe.h5"),
      snapshot_times_(continued.snapshot_times),
      continues_file_(true) {
  if (!std::filesystem::exists(h5_path_))
    throw std::runtime_error(h5_path_.string() + ": missing (a resumed run continues the results file of its "
                                                 "checkpoint, which must be copied there first)");
  file_ = std::make_unique<H5File>(h5_path_, H5File::Mode::append);
  const std::vector<std::size_t> expected{model.n_nodes, 3};
  const std::vector<std::size_t> found = file_->shape("/mesh/points");
  if (found != expected)
    throw std::runtime_error(h5_path_.string() + ": /mesh/points has " + std::to_string(found.empty() ? 0 : found[0]) +
                             " nodes, the model " + std::to_string(model.n_nodes) +
                             " (the results file is not this case's)");
  write_xdmf();
}

ResultsWriter::State ResultsWriter::state() const {
  if (!pending_.empty())
    throw std::logic_error("results writer: state() with " + std::to_string(pending_.size()) +
                           " samples not flushed (call flush() first)");
  return {snapshot_times_};
}

ResultsWriter::~ResultsWriter() {
  try {
    flush();
  } catch (...) {  // never lose the rest of the file to an error while closing
  }
}

void ResultsWriter::write_initial_interface_forces(const std::vector<double>& forces) {
  file_->write("/interface/initial_forces", forces, {forces.size() / 3, 3});
  file_->flush();
}

void ResultsWriter::run_attribute(const std::string& name, double value) { file_->attribute("/run", name, value); }

void ResultsWriter::run_attribute(const std::string& name, const std::string& value) {
  file_->attribute("/run", name, value);
}

void ResultsWriter::add_sample(const SeriesSample& sample) {
  pending_.push_back(sample);
  if (pending_.size() >= 256) flush();
}

void ResultsWriter::flush() {
  if (!pending_.empty()) {
    const auto column = [&](double SeriesSample::*member) {
      std::vector<double> values;
      values.reserve(pending_.size());
      for (const SeriesSample& s : pending_) values.push_back(s.*member);
      return values;
    };
    file_->append("/series/time", column(&SeriesSample::time));
    file_->append("/series/leading_end_displacement", column(&SeriesSample::leading_end_displacement));
    file_->append("/series/pull_force", column(&SeriesSample::pull_force));
    file_->append("/series/gauge_strain", column(&SeriesSample::gauge_strain));
    file_->append("/series/kinetic_energy", column(&SeriesSample::kinetic_energy));
    file_->append("/series/internal_energy", column(&SeriesSample::internal_energy));
    file_->append("/series/out_of_balance", column(&SeriesSample::out_of_balance));
    file_->append("/series/time_step", column(&SeriesSample::time_step));
    file_->append("/series/actuator_work", column(&SeriesSample::actuator_work));
    file_->append("/series/load_work", column(&SeriesSample::load_work));
    file_->append("/series/damping_loss", column(&SeriesSample::damping_loss));
    pending_.clear();
  }
  file_->flush();
}

std::string ResultsWriter::add_snapshot(const std::string& label, double time, double leading_end_displacement,
                                        const std::vector<double>& displacement) {
  const std::string name = snapshot_name(snapshot_times_.size());
  const std::string group = "/profiles/" + name;
  file_->ensure_group(group);
  file_->attribute(group, "time", time);
  file_->attribute(group, "leading_end_displacement", leading_end_displacement);
  file_->attribute(group, "label", label);
  for (const LineProfile& line : line_profiles(model_, displacement)) {
    const std::string base = group + "/" + line.name;
    file_->write(base + "/x", line.x);
    file_->write(base + "/ux", line.ux);
    file_->write(base + "/uy", line.uy);
    file_->write(base + "/uz", line.uz);
    file_->write(base + "/x_mid", line.x_mid);
    file_->write(base + "/axial_strain", line.axial_strain);
    file_->attribute(base, "theta_degrees", line.theta_degrees);
  }
  file_->write("/fields/" + name + "/displacement", displacement, {model_.n_nodes, 3});
  snapshot_times_.push_back(time);
  flush();
  write_xdmf();
  return name;
}

void ResultsWriter::write_summary(const nlohmann::ordered_json& summary) {
  // Each object a group, its numbers and texts the group's attributes.
  const auto write_group = [&](const auto& self, const std::string& group, const nlohmann::ordered_json& object) -> void {
    file_->ensure_group(group);
    for (const auto& [key, value] : object.items()) {
      if (value.is_object())
        self(self, group + "/" + key, value);
      else if (value.is_number())
        file_->attribute(group, key, value.template get<double>());
      else if (value.is_null())
        file_->attribute(group, key, std::numeric_limits<double>::quiet_NaN());
      else if (value.is_string())
        file_->attribute(group, key, value.template get<std::string>());
      else
        throw std::logic_error("fe summary: " + group + "/" + key + " is a " + value.type_name() +
                               " (expected an object, a number or a text)");
    }
  };
  write_group(write_group, "/summary", summary);
  file_->flush();
  std::ofstream json(directory_ / "fe_summary.json");
  json << summary.dump(2) << "\n";
  if (!json) throw std::runtime_error((directory_ / "fe_summary.json").string() + ": write failed");
}

void ResultsWriter::write_xdmf() const {
  std::ofstream out(directory_ / "fe.xdmf");
  const std::string h5 = h5_path_.filename().string();
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"pipe\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < snapshot_times_.size(); ++k) {
    out << "   <Grid Name=\"snapshot " << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << snapshot_times_[k] << "\"/>\n"
        << "    <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"" << model_.n_elements << "\">\n"
        << "     <DataItem Dimensions=\"" << model_.n_elements << " 8\" NumberType=\"Int\" Precision=\"8\" "
        << "Format=\"HDF\">" << h5 << ":/mesh/hexahedra</DataItem>\n    </Topology>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n     <DataItem Dimensions=\"" << model_.n_nodes
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":/mesh/points</DataItem>\n"
        << "    </Geometry>\n"
        << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << model_.n_nodes << " 3\" NumberType=\"Float\" Precision=\"8\" "
        << "Format=\"HDF\">" << h5 << ":/fields/" << snapshot_name(k) << "/displacement</DataItem>\n"
        << "    </Attribute>\n   </Grid>\n";
  }
  out << "  </Grid>\n </Domain>\n</Xdmf>\n";
}

}  // namespace fdcosim::fe
