#include "fdcosim/dem/io/hdf5_file.hpp"

#include <hdf5.h>

#include <functional>
#include <type_traits>

namespace fdcosim::dem {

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
// what failed, so the stack is silenced once.
void silence_hdf5_errors() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

template <typename T>
hid_t memory_type();
template <>
hid_t memory_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t memory_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t memory_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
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
                                          : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT,
                                                      H5P_DEFAULT);
      break;
  }
  if (id_ < 0) fail(mode == Mode::read ? "cannot open for reading" : "cannot open for writing");
}

Hdf5File::~Hdf5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void Hdf5File::fail(const std::string& what) const {
  throw Hdf5Error(path_.string() + ": " + what);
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
    Handle created(H5Gcreate2(id_, prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    if (!created.valid()) fail("cannot create group " + prefix);
  }
}

namespace {

template <typename T>
void write_dataset(hid_t file, const std::string& name, const std::vector<T>& values,
                   std::size_t columns, const std::function<void(const std::string&)>& fail) {
  if (columns == 0 || values.size() % columns != 0) {
    fail("dataset " + name + ": " + std::to_string(values.size()) +
         " values do not fill rows of " + std::to_string(columns));
  }
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(file, name.c_str(), H5P_DEFAULT);
  const hsize_t dims[2] = {values.size() / columns, columns};
  Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  Handle set(H5Dcreate2(file, name.c_str(), memory_type<T>(), space.get(), H5P_DEFAULT,
                        H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  if (!set.valid()) fail("cannot create dataset " + name);
  if (!values.empty() &&
      H5Dwrite(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    fail("cannot write dataset " + name);
  }
}

template <typename T>
std::vector<T> read_dataset(hid_t file, const std::string& name,
                            const std::function<void(const std::string&)>& fail) {
  Handle set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("missing dataset " + name);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) fail("cannot size dataset " + name);
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count > 0 &&
      H5Dread(set.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    fail("cannot read dataset " + name);
  }
  return values;
}

}  // namespace

void Hdf5File::write(const std::string& dataset, const std::vector<double>& values,
                     std::size_t columns) {
  write_dataset(id_, dataset, values, columns, [this](const std::string& m) { fail(m); });
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int64_t>& values,
                     std::size_t columns) {
  write_dataset(id_, dataset, values, columns, [this](const std::string& m) { fail(m); });
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::uint64_t>& values,
                     std::size_t columns) {
  write_dataset(id_, dataset, values, columns, [this](const std::string& m) { fail(m); });
}
std::vector<double> Hdf5File::read_doubles(const std::string& dataset) const {
  return read_dataset<double>(id_, dataset, [this](const std::string& m) { fail(m); });
}
std::vector<std::int64_t> Hdf5File::read_int64(const std::string& dataset) const {
  return read_dataset<std::int64_t>(id_, dataset, [this](const std::string& m) { fail(m); });
}
std::vector<std::uint64_t> Hdf5File::read_uint64(const std::string& dataset) const {
  return read_dataset<std::uint64_t>(id_, dataset, [this](const std::string& m) { fail(m); });
}

std::size_t Hdf5File::size_of(const std::string& dataset) const {
  Handle set(H5Dopen2(id_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("missing dataset " + dataset);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  return static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
}

namespace {

Handle open_object(hid_t file, const std::string& object) {
  return Handle(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
}

template <typename T>
void write_scalar_attribute(hid_t object, const std::string& name, const T& value) {
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name.c_str(), memory_type<T>(), space.get(), H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Aclose);
  H5Awrite(attribute.get(), memory_type<T>(), &value);
}

}  // namespace

void Hdf5File::set_attribute(const std::string& object, const std::string& name, double value) {
  Handle target = open_object(id_, object);
  if (!target.valid()) fail("missing object " + object);
  write_scalar_attribute(target.get(), name, value);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name,
                             std::int64_t value) {
  Handle target = open_object(id_, object);
  if (!target.valid()) fail("missing object " + object);
  write_scalar_attribute(target.get(), name, value);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name,
                             const std::string& value) {
  Handle target = open_object(id_, object);
  if (!target.valid()) fail("missing object " + object);
  if (H5Aexists(target.get(), name.c_str()) > 0) H5Adelete(target.get(), name.c_str());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(
      H5Acreate2(target.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  const std::string stored = value.empty() ? std::string(1, '\0') : value;
  if (H5Awrite(attribute.get(), type.get(), stored.data()) < 0) fail("cannot write attribute " + name);
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  Handle target = open_object(id_, object);
  return target.valid() && H5Aexists(target.get(), name.c_str()) > 0;
}

namespace {

template <typename T>
T read_scalar_attribute(hid_t file, const std::string& object, const std::string& name,
                        const std::function<void(const std::string&)>& fail) {
  Handle target = open_object(file, object);
  if (!target.valid()) fail("missing object " + object);
  Handle attribute(H5Aopen(target.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) fail("missing attribute " + object + "@" + name);
  T value{};
  if (H5Aread(attribute.get(), memory_type<T>(), &value) < 0) {
    fail("cannot read attribute " + object + "@" + name);
  }
  return value;
}

}  // namespace

double Hdf5File::attribute_double(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<double>(id_, object, name, [this](const std::string& m) { fail(m); });
}

std::int64_t Hdf5File::attribute_int64(const std::string& object, const std::string& name) const {
  return read_scalar_attribute<std::int64_t>(id_, object, name,
                                             [this](const std::string& m) { fail(m); });
}

std::string Hdf5File::attribute_text(const std::string& object, const std::string& name) const {
  Handle target = open_object(id_, object);
  if (!target.valid()) fail("missing object " + object);
  Handle attribute(H5Aopen(target.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) fail("missing attribute " + object + "@" + name);
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  if (H5Aread(attribute.get(), type.get(), value.data()) < 0) {
    fail("cannot read attribute " + object + "@" + name);
  }
  while (!value.empty() && value.back() == '\0') value.pop_back();
  return value;
}

}  // namespace fdcosim::dem
