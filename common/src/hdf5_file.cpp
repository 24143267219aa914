#include "fdcosim/common/hdf5_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <type_traits>

namespace fdcosim::common {

namespace {

static_assert(std::is_same_v<hid_t, std::int64_t>, "HDF5 >= 1.10 uses 64-bit ids");

// Closes an HDF5 object id when leaving scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its own error stack by default; the messages thrown here say
// what failed, so the stack is silenced once. And HDF5's exit handler is
// turned off before the library's first use: after a write fails (a full
// disk) the file cannot be closed, stays in HDF5's table, and the exit
// handler's second try to close it crashes in HDF5 1.10 (H5F__close_cb), so
// that a process which reported the full disk cleanly would die of SIGSEGV.
// Every file is closed by its Hdf5File; the system frees the rest at exit.
void silence_hdf5_errors() {
  static const bool silenced = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

template <typename T>
hid_t memory_type() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
  if constexpr (std::is_same_v<T, std::uint32_t>) return H5T_NATIVE_UINT32;
  if constexpr (std::is_same_v<T, std::uint16_t>) return H5T_NATIVE_UINT16;
}

std::string parent_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
}

// Rows per chunk of a growing dataset: about 32 KiB of doubles per chunk.
hsize_t chunk_rows(std::size_t width) { return std::max<hsize_t>(1, 4096 / std::max<std::size_t>(width, 1)); }

template <typename T>
void write_dataset(Hdf5File& file, const std::string& name, const std::vector<T>& values,
                   std::vector<hsize_t> dims) {
  if (dims.empty()) dims = {values.size()};
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  if (count != values.size()) {
    std::string shape;
    for (const hsize_t d : dims) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
    file.fail("dataset " + name + ": " + std::to_string(values.size()) + " values do not fill " + shape);
  }
  file.ensure_group(parent_of(name));
  const hid_t id = file.id();
  if (H5Lexists(id, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(id, name.c_str(), H5P_DEFAULT);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle set(H5Dcreate2(id, name.c_str(), memory_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  if (!set.valid()) file.fail("cannot create dataset " + name);
  if (!values.empty() && H5Dwrite(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    file.fail("cannot write dataset " + name);
}

template <typename T>
void write_columns(Hdf5File& file, const std::string& name, const std::vector<T>& values, std::size_t columns) {
  if (columns == 0 || values.size() % columns != 0) {
    file.fail("dataset " + name + ": " + std::to_string(values.size()) + " values do not fill rows of " +
              std::to_string(columns));
  }
  if (columns == 1) {
    write_dataset(file, name, values, {});
  } else {
    write_dataset(file, name, values, {values.size() / columns, columns});
  }
}

template <typename T>
void write_shaped(Hdf5File& file, const std::string& name, const std::vector<T>& values,
                  const std::vector<std::size_t>& dims) {
  write_dataset(file, name, values, std::vector<hsize_t>(dims.begin(), dims.end()));
}

template <typename T>
std::vector<T> read_dataset(const Hdf5File& file, const std::string& name) {
  Handle set(H5Dopen2(file.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) file.fail("missing dataset " + name);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) file.fail("cannot size dataset " + name);
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count > 0 && H5Dread(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    file.fail("cannot read dataset " + name);
  return values;
}

template <typename T>
std::vector<T> read_row(const Hdf5File& file, const std::string& name, std::size_t row) {
  Handle set(H5Dopen2(file.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) file.fail("missing dataset " + name);
  Handle file_space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(file_space.get());
  if (rank < 1 || rank > 2) file.fail("dataset " + name + " is not 1-D or 2-D");
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(file_space.get(), dims, nullptr);
  if (row >= dims[0]) {
    file.fail("dataset " + name + " has " + std::to_string(dims[0]) + " rows, no row " + std::to_string(row));
  }
  std::vector<T> values(rank == 2 ? dims[1] : 1);
  if (values.empty()) return values;
  const hsize_t start[2] = {row, 0};
  const hsize_t count[2] = {1, values.size()};
  if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
    file.fail("cannot select row " + std::to_string(row) + " of " + name);
  const hsize_t memory_dims[1] = {values.size()};
  Handle memory_space(H5Screate_simple(1, memory_dims, nullptr), H5Sclose);
  if (H5Dread(set.get(), memory_type<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT, values.data()) < 0)
    file.fail("cannot read row " + std::to_string(row) + " of " + name);
  return values;
}

void write_attribute(Hdf5File& file, const std::string& object, const std::string& name, hid_t type,
                     const void* value) {
  // The object an attribute belongs to is created as a group when missing.
  if (!file.exists(object)) file.ensure_group(object);
  Handle target(H5Oopen(file.id(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!target.valid()) file.fail("cannot open object " + object);
  if (H5Aexists(target.get(), name.c_str()) > 0) H5Adelete(target.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(target.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) file.fail("cannot create attribute " + object + "@" + name);
  if (H5Awrite(attribute.get(), type, value) < 0) file.fail("cannot write attribute " + object + "@" + name);
}

template <typename T>
T read_scalar_attribute(const Hdf5File& file, const std::string& object, const std::string& name) {
  Handle target(H5Oopen(file.id(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!target.valid()) file.fail("missing object " + object);
  Handle attribute(H5Aopen(target.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) file.fail("missing attribute " + object + "@" + name);
  T value{};
  if (H5Aread(attribute.get(), memory_type<T>(), &value) < 0) file.fail("cannot read attribute " + object + "@" + name);
  return value;
}

}  // namespace

Hdf5File::Hdf5File(const std::filesystem::path& path, Mode mode) : path_(path) {
  silence_hdf5_errors();
  switch (mode) {
    case Mode::read:
      id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      break;
    case Mode::create:
      id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      break;
    case Mode::append:
      id_ = std::filesystem::exists(path) ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                                          : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      break;
  }
  if (id_ < 0) fail(mode == Mode::read ? "cannot open for reading" : "cannot open for writing");
}

Hdf5File::~Hdf5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void Hdf5File::fail(const std::string& what) const {
  // HDF5's own messages do not say why the file system refused; the errno
  // of its failed read or write does. Only the reasons a disk gives are
  // named (an older errno, from a probe that was expected to fail, would mislead).
  const int error = errno;
  const bool from_the_disk = error == ENOSPC || error == EDQUOT || error == EIO || error == EROFS ||
                             error == EACCES || error == EFBIG;
  throw Hdf5Error(path_.string() + ": " + what + (from_the_disk ? std::string(": ") + std::strerror(error) : ""));
}

bool Hdf5File::exists(const std::string& object) const {
  // Walk the path one link at a time: H5Lexists fails on missing parents.
  std::size_t position = 0;
  while (position != std::string::npos) {
    position = object.find('/', position + 1);
    const std::string prefix = object.substr(0, position);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(id_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

void Hdf5File::ensure_group(const std::string& group) {
  std::size_t position = 0;
  while (position != std::string::npos) {
    position = group.find('/', position + 1);
    const std::string prefix = group.substr(0, position);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(id_, prefix.c_str(), H5P_DEFAULT) > 0) continue;
    Handle created(H5Gcreate2(id_, prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!created.valid()) fail("cannot create group " + prefix);
  }
}

void Hdf5File::write(const std::string& dataset, const std::vector<double>& values, std::size_t columns) {
  write_columns(*this, dataset, values, columns);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int64_t>& values, std::size_t columns) {
  write_columns(*this, dataset, values, columns);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::uint64_t>& values, std::size_t columns) {
  write_columns(*this, dataset, values, columns);
}
void Hdf5File::write(const std::string& dataset, const std::vector<double>& values,
                     const std::vector<std::size_t>& dims) {
  write_shaped(*this, dataset, values, dims);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int64_t>& values,
                     const std::vector<std::size_t>& dims) {
  write_shaped(*this, dataset, values, dims);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::uint64_t>& values,
                     const std::vector<std::size_t>& dims) {
  write_shaped(*this, dataset, values, dims);
}

std::vector<double> Hdf5File::read_doubles(const std::string& dataset) const {
  return read_dataset<double>(*this, dataset);
}
std::vector<std::int64_t> Hdf5File::read_int64(const std::string& dataset) const {
  return read_dataset<std::int64_t>(*this, dataset);
}
std::vector<std::uint64_t> Hdf5File::read_uint64(const std::string& dataset) const {
  return read_dataset<std::uint64_t>(*this, dataset);
}
std::vector<double> Hdf5File::read_row_doubles(const std::string& dataset, std::size_t row) const {
  return read_row<double>(*this, dataset, row);
}
std::vector<std::uint64_t> Hdf5File::read_row_uint64(const std::string& dataset, std::size_t row) const {
  return read_row<std::uint64_t>(*this, dataset, row);
}

std::size_t Hdf5File::size_of(const std::string& dataset) const {
  std::size_t size = 1;
  for (const std::size_t d : shape(dataset)) size *= d;
  return size;
}

std::vector<std::size_t> Hdf5File::shape(const std::string& dataset) const {
  Handle set(H5Dopen2(id_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("missing dataset " + dataset);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("cannot size dataset " + dataset);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return std::vector<std::size_t>(dims.begin(), dims.end());
}

void Hdf5File::append(const std::string& dataset, const std::vector<double>& values) {
  Hdf5GrowingDataset<double>(*this, dataset, 0).append(values.data(), values.size());
}

void Hdf5File::flush() {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) fail("cannot flush");
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, double value) {
  write_attribute(*this, object, name, H5T_NATIVE_DOUBLE, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::int64_t value) {
  write_attribute(*this, object, name, H5T_NATIVE_INT64, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::uint64_t value) {
  write_attribute(*this, object, name, H5T_NATIVE_UINT64, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::uint32_t value) {
  write_attribute(*this, object, name, H5T_NATIVE_UINT32, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::uint16_t value) {
  write_attribute(*this, object, name, H5T_NATIVE_UINT16, &value);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  // A fixed-length string of the text's length (one NUL for empty text, as
  // HDF5 has no zero-length strings).
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  const std::string stored = value.empty() ? std::string(1, '\0') : value;
  write_attribute(*this, object, name, type.get(), stored.data());
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  Handle target(H5Oopen(id_, object.c_str(), H5P_DEFAULT), H5Oclose);
  return target.valid() && H5Aexists(target.get(), name.c_str()) > 0;
}

double Hdf5File::attribute_double(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<double>(*this, object, name);
}
std::int64_t Hdf5File::attribute_int64(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<std::int64_t>(*this, object, name);
}
std::uint64_t Hdf5File::attribute_uint64(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<std::uint64_t>(*this, object, name);
}
std::uint32_t Hdf5File::attribute_uint32(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<std::uint32_t>(*this, object, name);
}
std::uint16_t Hdf5File::attribute_uint16(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<std::uint16_t>(*this, object, name);
}

std::string Hdf5File::attribute_text(const std::string& object, const std::string& name) const {
  Handle target(H5Oopen(id_, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!target.valid()) fail("missing object " + object);
  Handle attribute(H5Aopen(target.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) fail("missing attribute " + object + "@" + name);
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) fail("attribute " + object + "@" + name + " is not text");
  std::string value(H5Tget_size(type.get()), '\0');
  if (H5Aread(attribute.get(), type.get(), value.data()) < 0) fail("cannot read attribute " + object + "@" + name);
  while (!value.empty() && value.back() == '\0') value.pop_back();
  return value;
}

template <typename T>
Hdf5GrowingDataset<T>::Hdf5GrowingDataset(Hdf5File& file, const std::string& dataset, std::size_t width)
    : file_(file), name_(dataset), width_(width) {
  const int rank = width ? 2 : 1;
  if (file.exists(dataset)) {
    id_ = H5Dopen2(file.id(), dataset.c_str(), H5P_DEFAULT);
    if (id_ < 0) file.fail("cannot open dataset " + dataset);
    Handle space(H5Dget_space(id_), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != rank || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
        (width && dims[1] != width)) {
      H5Dclose(id_);
      file.fail("dataset " + dataset + " does not have rows of " + std::to_string(width) + " values");
    }
    rows_ = dims[0];
    return;
  }
  file.ensure_group(parent_of(dataset));
  const hsize_t dims[2] = {0, width};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, width};
  const hsize_t chunk[2] = {chunk_rows(width), width};
  Handle space(H5Screate_simple(rank, dims, max_dims), H5Sclose);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(properties.get(), rank, chunk);
  id_ = H5Dcreate2(file.id(), dataset.c_str(), memory_type<T>(), space.get(), H5P_DEFAULT, properties.get(),
                   H5P_DEFAULT);
  if (id_ < 0) file.fail("cannot create dataset " + dataset);
}

template <typename T>
Hdf5GrowingDataset<T>::~Hdf5GrowingDataset() {
  if (id_ >= 0) H5Dclose(id_);
}

template <typename T>
void Hdf5GrowingDataset<T>::append(const T* rows, std::size_t n_rows) {
  if (n_rows == 0) return;
  const int rank = width_ ? 2 : 1;
  const hsize_t new_dims[2] = {rows_ + n_rows, width_};
  if (H5Dset_extent(id_, new_dims) < 0) file_.fail("cannot extend dataset " + name_);
  Handle file_space(H5Dget_space(id_), H5Sclose);
  const hsize_t start[2] = {rows_, 0};
  const hsize_t count[2] = {n_rows, width_};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memory_space(H5Screate_simple(rank, count, nullptr), H5Sclose);
  if (H5Dwrite(id_, memory_type<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT, rows) < 0)
    file_.fail("cannot append to dataset " + name_);
  rows_ += n_rows;
}

template class Hdf5GrowingDataset<double>;
template class Hdf5GrowingDataset<std::int64_t>;
template class Hdf5GrowingDataset<std::uint64_t>;

}  // namespace fdcosim::common
