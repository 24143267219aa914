// A thin RAII layer over the HDF5 C API for the DEM's files: whole
// contiguous arrays of double / int64 / uint64 written and read by dataset
// path, and scalar attributes. Every failure throws Hdf5Error naming the file
// and the object, so a bad or truncated file never passes silently.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::dem {

class Hdf5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Hdf5File {
 public:
  enum class Mode { read, create, append };
  Hdf5File(const std::filesystem::path& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Creates the group (and its parents) if it does not exist.
  void ensure_group(const std::string& group);
  bool exists(const std::string& object) const;

  /// A dataset of `rows` × `columns` (columns 1 writes a 1-D dataset).
  void write(const std::string& dataset, const std::vector<double>& values, std::size_t columns = 1);
  void write(const std::string& dataset, const std::vector<std::int64_t>& values,
             std::size_t columns = 1);
  void write(const std::string& dataset, const std::vector<std::uint64_t>& values,
             std::size_t columns = 1);
  std::vector<double> read_doubles(const std::string& dataset) const;
  std::vector<std::int64_t> read_int64(const std::string& dataset) const;
  std::vector<std::uint64_t> read_uint64(const std::string& dataset) const;
  /// Number of elements of a dataset (product of its dimensions).
  std::size_t size_of(const std::string& dataset) const;

  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  double attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t attribute_int64(const std::string& object, const std::string& name) const;
  std::string attribute_text(const std::string& object, const std::string& name) const;
  bool has_attribute(const std::string& object, const std::string& name) const;

 private:
  [[noreturn]] void fail(const std::string& what) const;
  std::filesystem::path path_;
  std::int64_t id_ = -1;
};

}  // namespace fdcosim::dem
