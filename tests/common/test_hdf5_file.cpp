// The shared HDF5 helper (fdcosim/common/hdf5_file.hpp) every output file is
// written with: datasets, growing datasets and attributes read back bit for
// bit (the files are native-type, so nothing may be converted on the way), in
// the shape they were written, and failures name the file and the object.
#include <fdcosim/common/hdf5_file.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace fdcosim::common {
namespace {

std::filesystem::path scratch_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("fdcosim_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

template <typename T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Doubles whose bits a conversion would change: signed zero, a subnormal,
// the extremes, infinities and a NaN.
std::vector<double> awkward_doubles() {
  using limits = std::numeric_limits<double>;
  return {0.0, -0.0, limits::denorm_min(), limits::min(), limits::max(), -limits::max(), limits::infinity(),
          -limits::infinity(), limits::quiet_NaN(), 1.0 / 3.0, -2.5e-300, 6.02214076e23};
}

TEST(Hdf5File, DatasetsReadBackBitForBitInTheirShape) {
  const auto path = scratch_file("datasets.h5");
  const std::vector<double> doubles = awkward_doubles();
  const std::vector<std::int64_t> signed_values = {std::numeric_limits<std::int64_t>::min(), -1, 0, 1,
                                                   std::numeric_limits<std::int64_t>::max(), 42};
  const std::vector<std::uint64_t> unsigned_values = {0, 1, std::numeric_limits<std::uint64_t>::max(),
                                                      std::uint64_t{1} << 63};
  {
    Hdf5File file(path, Hdf5File::Mode::create);
    file.write("/flat", doubles);
    file.write("/deep/group/rows", doubles, 3);       // 4 x 3; the groups are created on the way
    file.write("/cube", doubles, {2, 3, 2});          // any rank
    file.write("/signed", signed_values, 2);
    file.write("/unsigned", unsigned_values, std::vector<std::size_t>{4, 1});
    file.write("/empty", std::vector<double>{});
    file.write("/replaced", std::vector<double>{1.0, 2.0});
    file.write("/replaced", std::vector<double>{3.0});  // a second write replaces the first
  }
  const Hdf5File file(path, Hdf5File::Mode::read);
  EXPECT_TRUE(bitwise_equal(file.read_doubles("/flat"), doubles));
  EXPECT_TRUE(bitwise_equal(file.read_doubles("/deep/group/rows"), doubles));
  EXPECT_TRUE(bitwise_equal(file.read_doubles("/cube"), doubles));
  EXPECT_TRUE(bitwise_equal(file.read_int64("/signed"), signed_values));
  EXPECT_TRUE(bitwise_equal(file.read_uint64("/unsigned"), unsigned_values));
  EXPECT_TRUE(file.read_doubles("/empty").empty());
  EXPECT_EQ(file.read_doubles("/replaced"), std::vector<double>{3.0});

  EXPECT_EQ(file.shape("/flat"), std::vector<std::size_t>{12});
  EXPECT_EQ(file.shape("/deep/group/rows"), (std::vector<std::size_t>{4, 3}));
  EXPECT_EQ(file.shape("/cube"), (std::vector<std::size_t>{2, 3, 2}));
  EXPECT_EQ(file.shape("/unsigned"), (std::vector<std::size_t>{4, 1}));
  EXPECT_EQ(file.size_of("/signed"), signed_values.size());
  EXPECT_TRUE(bitwise_equal(file.read_row_doubles("/deep/group/rows", 2), {doubles[6], doubles[7], doubles[8]}));
  EXPECT_TRUE(bitwise_equal(file.read_row_doubles("/flat", 8), {doubles[8]}));  // the NaN
  EXPECT_TRUE(file.exists("/deep/group"));
  EXPECT_FALSE(file.exists("/deep/missing/rows"));
}

TEST(Hdf5File, GrowingDatasetsKeepEveryRowAcrossReopening) {
  const auto path = scratch_file("growing.h5");
  const std::vector<double> doubles = awkward_doubles();  // 12 values: 4 rows of 3
  const std::vector<std::uint64_t> steps = {7, std::numeric_limits<std::uint64_t>::max(), 0};
  {
    Hdf5File file(path, Hdf5File::Mode::create);
    Hdf5GrowingDataset<double> rows(file, "/stream/values", 3);
    rows.append(doubles.data());                // one row
    rows.append(doubles.data() + 3, 2);         // two at once
    Hdf5GrowingDataset<std::uint64_t> scalars(file, "/stream/step", 0);
    for (const std::uint64_t step : steps) scalars.append(&step);
    file.append("/series/time", {doubles.begin(), doubles.begin() + 5});
    file.append("/series/time", {doubles.begin() + 5, doubles.end()});
  }
  {
    Hdf5File file(path, Hdf5File::Mode::append);  // an existing growing dataset is continued
    Hdf5GrowingDataset<double> rows(file, "/stream/values", 3);
    EXPECT_EQ(rows.rows(), 3u);
    rows.append(doubles.data() + 9);
    EXPECT_THROW(Hdf5GrowingDataset<double>(file, "/stream/values", 4), Hdf5Error);  // other row width
  }
  const Hdf5File file(path, Hdf5File::Mode::read);
  EXPECT_EQ(file.shape("/stream/values"), (std::vector<std::size_t>{4, 3}));
  EXPECT_TRUE(bitwise_equal(file.read_doubles("/stream/values"), doubles));
  EXPECT_TRUE(bitwise_equal(file.read_uint64("/stream/step"), steps));
  EXPECT_TRUE(bitwise_equal(file.read_row_uint64("/stream/step", 1), {steps[1]}));
  EXPECT_TRUE(bitwise_equal(file.read_row_doubles("/stream/values", 3), {doubles[9], doubles[10], doubles[11]}));
  EXPECT_TRUE(bitwise_equal(file.read_doubles("/series/time"), doubles));
  EXPECT_EQ(file.shape("/series/time"), std::vector<std::size_t>{12});
}

TEST(Hdf5File, AttributesReadBackBitForBit) {
  const auto path = scratch_file("attributes.h5");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    Hdf5File file(path, Hdf5File::Mode::create);
    file.write("/data", std::vector<double>{1.0});
    file.set_attribute("/", "negative_zero", -0.0);
    file.set_attribute("/", "not_a_number", nan);
    file.set_attribute("/data", "int64", std::numeric_limits<std::int64_t>::min());
    file.set_attribute("/data", "uint64", std::numeric_limits<std::uint64_t>::max());
    file.set_attribute("/data", "uint32", std::numeric_limits<std::uint32_t>::max());
    file.set_attribute("/data", "uint16", std::uint16_t{65535});
    file.set_attribute("/run", "scheme", std::string("serial"));  // /run does not exist: made a group
    file.set_attribute("/run", "empty", std::string());
    file.set_attribute("/run", "replaced", 1.0);
    file.set_attribute("/run", "replaced", 2.0);
  }
  const Hdf5File file(path, Hdf5File::Mode::read);
  const double negative_zero = file.attribute_double("/", "negative_zero");
  const double not_a_number = file.attribute_double("/", "not_a_number");
  const double expected_zero = -0.0;
  EXPECT_EQ(std::memcmp(&negative_zero, &expected_zero, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&not_a_number, &nan, sizeof(double)), 0);
  EXPECT_EQ(file.attribute_int64("/data", "int64"), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(file.attribute_uint64("/data", "uint64"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(file.attribute_uint32("/data", "uint32"), std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(file.attribute_uint16("/data", "uint16"), 65535);
  EXPECT_EQ(file.attribute_text("/run", "scheme"), "serial");
  EXPECT_EQ(file.attribute_text("/run", "empty"), "");
  EXPECT_EQ(file.attribute_double("/run", "replaced"), 2.0);
  EXPECT_TRUE(file.has_attribute("/run", "scheme"));
  EXPECT_FALSE(file.has_attribute("/run", "missing"));
  EXPECT_FALSE(file.has_attribute("/missing", "scheme"));
}

// What a reader of a bad file is told: the file and the object.
std::string failure_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const Hdf5Error& error) {
    return error.what();
  }
  return "no error";
}

TEST(Hdf5File, FailuresNameTheFileAndTheObject) {
  const auto path = scratch_file("failures.h5");
  {
    Hdf5File file(path, Hdf5File::Mode::create);
    file.write("/values", std::vector<double>{1.0, 2.0, 3.0});
    EXPECT_EQ(failure_of([&] { file.write("/rows", std::vector<double>{1.0, 2.0, 3.0}, 2); }),
              path.string() + ": dataset /rows: 3 values do not fill rows of 2");
    EXPECT_EQ(failure_of([&] { file.write("/box", std::vector<double>{1.0, 2.0, 3.0}, {2, 2}); }),
              path.string() + ": dataset /box: 3 values do not fill 2 x 2");
  }
  const Hdf5File file(path, Hdf5File::Mode::read);
  EXPECT_EQ(failure_of([&] { file.read_doubles("/missing"); }), path.string() + ": missing dataset /missing");
  EXPECT_EQ(failure_of([&] { file.attribute_double("/values", "dt"); }),
            path.string() + ": missing attribute /values@dt");
  EXPECT_EQ(failure_of([&] { file.read_row_doubles("/values", 3); }),
            path.string() + ": dataset /values has 3 rows, no row 3");

  const auto not_hdf5 = scratch_file("not_hdf5.h5");
  std::ofstream(not_hdf5) << "not an HDF5 file\n";
  EXPECT_EQ(failure_of([&] { Hdf5File(not_hdf5, Hdf5File::Mode::read); }),
            not_hdf5.string() + ": cannot open for reading");
}

}  // namespace
}  // namespace fdcosim::common
