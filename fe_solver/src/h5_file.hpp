// The FE results file: the shared HDF5 helper (fdcosim/common/hdf5_file.hpp),
// created (truncated) when opened unless told otherwise, with the FE's names: attribute() for
// set_attribute() and dimensions as hsize_t. Private to fe_solver.
#pragma once

#include "fdcosim/common/hdf5_file.hpp"

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

namespace fdcosim::fe {

class H5File : public common::Hdf5File {
 public:
  explicit H5File(const std::filesystem::path& path, Mode mode = Mode::create) : Hdf5File(path, mode) {}

  using Hdf5File::write;
  /// A dataset of the given dimensions (row-major; empty: 1-D of every value).
  template <typename Value>
  void write(const std::string& path, const std::vector<Value>& values, const std::vector<hsize_t>& dims) {
    write(path, values, std::vector<std::size_t>(dims.begin(), dims.end()));
  }

  /// A scalar attribute (double or text) of a group, made with its parents if missing.
  template <typename Value>
  void attribute(const std::string& object, const std::string& name, const Value& value) {
    set_attribute(object, name, value);
  }
};

}  // namespace fdcosim::fe
