// One RAII layer over the HDF5 C API for every fdcosim file (the DEM's
// states and results, the FE results, the coupler's trace): whole arrays of
// double / int64 / uint64 written and read by dataset path, datasets that grow
// by rows, and scalar attributes. Groups on the way to a dataset are created
// when it is written. Every failure throws Hdf5Error naming the file and the
// object, so a bad or truncated file never passes silently. hdf5.h stays
// behind this header: a user of it needs no HDF5 include path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdcosim::common {

class Hdf5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Hdf5File {
 public:
  /// read: an existing file, read only; create: a new file (truncates);
  /// append: opens an existing file for writing, creates it if missing.
  enum class Mode { read, create, append };
  Hdf5File(const std::filesystem::path& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Creates the group (and its parents) if it does not exist.
  void ensure_group(const std::string& group);
  /// Whether the object exists (false also when one of its parents is missing).
  bool exists(const std::string& object) const;

  /// A dataset of `rows` × `columns` (columns 1 writes a 1-D dataset); an
  /// existing dataset of that path is replaced.
  void write(const std::string& dataset, const std::vector<double>& values, std::size_t columns = 1);
  void write(const std::string& dataset, const std::vector<std::int64_t>& values, std::size_t columns = 1);
  void write(const std::string& dataset, const std::vector<std::uint64_t>& values, std::size_t columns = 1);
  /// A dataset of the given dimensions (row-major; empty: 1-D of every value).
  void write(const std::string& dataset, const std::vector<double>& values, const std::vector<std::size_t>& dims);
  void write(const std::string& dataset, const std::vector<std::int64_t>& values,
             const std::vector<std::size_t>& dims);
  void write(const std::string& dataset, const std::vector<std::uint64_t>& values,
             const std::vector<std::size_t>& dims);

  std::vector<double> read_doubles(const std::string& dataset) const;
  std::vector<std::int64_t> read_int64(const std::string& dataset) const;
  std::vector<std::uint64_t> read_uint64(const std::string& dataset) const;
  /// Row `row` of a dataset (a 1-D dataset's row is one value).
  std::vector<double> read_row_doubles(const std::string& dataset, std::size_t row) const;
  std::vector<std::uint64_t> read_row_uint64(const std::string& dataset, std::size_t row) const;
  /// Number of elements of a dataset (product of its dimensions).
  std::size_t size_of(const std::string& dataset) const;
  /// The dimensions of a dataset, slowest first.
  std::vector<std::size_t> shape(const std::string& dataset) const;

  /// Appends to an extendable 1-D dataset of doubles, created on first use.
  void append(const std::string& dataset, const std::vector<double>& values);
  /// Pushes everything written so far to disk.
  void flush();

  /// A scalar attribute of a group or dataset, replacing one of that name; a
  /// missing object is created as a group.
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& name, std::uint64_t value);
  void set_attribute(const std::string& object, const std::string& name, std::uint32_t value);
  void set_attribute(const std::string& object, const std::string& name, std::uint16_t value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  double attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t attribute_int64(const std::string& object, const std::string& name) const;
  std::uint64_t attribute_uint64(const std::string& object, const std::string& name) const;
  std::uint32_t attribute_uint32(const std::string& object, const std::string& name) const;
  std::uint16_t attribute_uint16(const std::string& object, const std::string& name) const;
  std::string attribute_text(const std::string& object, const std::string& name) const;
  bool has_attribute(const std::string& object, const std::string& name) const;

  /// The HDF5 id of the open file (for Hdf5GrowingDataset).
  std::int64_t id() const { return id_; }
  /// Throws Hdf5Error "<path>: <what>".
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::filesystem::path path_;
  std::int64_t id_ = -1;
};

/// A dataset that grows by rows of `width` values (width 0: one value per
/// row, a 1-D dataset), kept open while rows are appended, for series written
/// step by step. Opens the dataset if it exists, creates it (and its groups)
/// otherwise. T is double, std::int64_t or std::uint64_t; the file must
/// outlive it.
template <typename T>
class Hdf5GrowingDataset {
 public:
  Hdf5GrowingDataset(Hdf5File& file, const std::string& dataset, std::size_t width);
  ~Hdf5GrowingDataset();
  Hdf5GrowingDataset(const Hdf5GrowingDataset&) = delete;
  Hdf5GrowingDataset& operator=(const Hdf5GrowingDataset&) = delete;

  /// Appends `n_rows` rows of width() values each (n_rows values for width 0).
  void append(const T* rows, std::size_t n_rows = 1);
  std::size_t width() const { return width_; }
  std::size_t rows() const { return rows_; }

 private:
  Hdf5File& file_;
  std::string name_;
  std::int64_t id_ = -1;
  std::size_t width_;
  std::size_t rows_ = 0;
};

extern template class Hdf5GrowingDataset<double>;
extern template class Hdf5GrowingDataset<std::int64_t>;
extern template class Hdf5GrowingDataset<std::uint64_t>;

}  // namespace fdcosim::common
