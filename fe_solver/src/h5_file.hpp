// The FE results file: the shared HDF5 helper (fdcosim/common/hdf5_file.hpp),
// created (truncated) when opened, with the FE's name for set_attribute.
// Private to fe_solver.
#pragma once

#include "fdcosim/common/hdf5_file.hpp"

#include <filesystem>
#include <string>

namespace fdcosim::fe {

class H5File : public common::Hdf5File {
 public:
  explicit H5File(const std::filesystem::path& path) : Hdf5File(path, Mode::create) {}

  /// A scalar attribute (double or text) of a group, made with its parents if missing.
  template <typename Value>
  void attribute(const std::string& object, const std::string& name, const Value& value) {
    set_attribute(object, name, value);
  }
};

}  // namespace fdcosim::fe
