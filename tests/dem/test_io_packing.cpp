// Packing files: CSV (bench/anchor format), YADE export.text, HDF5. What is
// checked: numbers survive a write/read cycle exactly (17 significant digits in
// text, binary in HDF5), the box comment is understood, and bad input is
// refused with the file and line named.
#include "fdcosim/dem/io/particle_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fdcosim::dem {
namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("fdcosim_test_io_" + std::to_string(::getpid()) + "_" + name);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

Packing sample_packing() {
  Packing packing;
  packing.add({0.1, 0.2, 0.3}, 0.0075);
  packing.add({1.0 / 3.0, 2.0 / 7.0, 1e-9}, 0.00123456789012345);
  packing.box = Box{{0, 0, 0}, {0.5, 0.5, 0.466955}};
  return packing;
}

void expect_identical(const Packing& read, const Packing& original) {
  EXPECT_EQ(read.positions, original.positions);
  EXPECT_EQ(read.radii, original.radii);
  ASSERT_TRUE(read.box.has_value());
  EXPECT_EQ(read.box->lower, original.box->lower);
  EXPECT_EQ(read.box->upper, original.box->upper);
}

TEST(IoPacking, AnchorCsvWithBoxComment) {
  const auto path = temp_file("anchor.csv");
  write_text(path,
             "# box 0 0 0 0.500000 0.500000 0.466955 porosity 0.4774 unbalanced 7.6e-03\n"
             "4.902505579e-01,4.604476661e-01,4.314247663e-02,9.749887506e-03\n"
             "\n"
             "# a comment in the middle\n"
             "1,2,3,0.5\n");
  const Packing packing = read_packing_text(path);
  ASSERT_EQ(packing.size(), 2u);
  ASSERT_TRUE(packing.box.has_value());
  EXPECT_EQ(packing.box->upper[2], 0.466955);
  EXPECT_EQ(packing.positions[0][1], 4.604476661e-01);
  EXPECT_EQ(packing.radii[1], 0.5);
  std::filesystem::remove(path);
}

TEST(IoPacking, YadeExportText) {
  const auto path = temp_file("yade.txt");
  write_text(path, "#format x_y_z_r\n0.1 0.2 0.3 0.01\n0.4\t0.5 0.6 0.02 7\n");
  const Packing packing = read_packing_text(path);
  ASSERT_EQ(packing.size(), 2u);
  EXPECT_FALSE(packing.box.has_value());
  EXPECT_EQ(packing.positions[1][2], 0.6);
  EXPECT_EQ(packing.radii[1], 0.02);
  std::filesystem::remove(path);
}

TEST(IoPacking, BadLinesAreRefusedWithTheirLineNumber) {
  const auto path = temp_file("bad.csv");
  write_text(path, "# box 0 0 0 1 1 1\n0,0,0,0.1\n0,0,abc,0.1\n");
  try {
    read_packing_text(path);
    FAIL() << "accepted a non-number";
  } catch (const PackingFileError& error) {
    EXPECT_NE(std::string(error.what()).find(":3:"), std::string::npos) << error.what();
  }
  write_text(path, "0,0,0,-0.1\n");
  EXPECT_THROW(read_packing_text(path), PackingFileError);
  write_text(path, "0,0,0\n");
  EXPECT_THROW(read_packing_text(path), PackingFileError);
  write_text(path, "# nothing\n");
  EXPECT_THROW(read_packing_text(path), PackingFileError);
  std::filesystem::remove(path);
}

// Two grains at one centre have no contact normal (NaN in the contact law),
// and grains overlapping by more than half the smaller radius are one grain
// counted twice: an imported packing holding either is refused, naming both
// lines. A touching pair (1 % overlap, as a settled packing holds) and a pair
// within the limit (40 %) are accepted.
TEST(IoPacking, CoincidentOrDeeplyOverlappingGrainsAreRefusedNamingTheLines) {
  const auto path = temp_file("overlap.csv");
  const auto message_of = [&](const std::string& text) {
    write_text(path, text);
    try {
      read_packing_text(path);
    } catch (const PackingFileError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  const std::string same = message_of("# grains\n0,0,0,0.1\n1,1,1,0.1\n0,0,0,0.1\n");
  EXPECT_NE(same.find(":4: the sphere there overlaps the sphere of line 2"), std::string::npos) << same;
  EXPECT_NE(same.find("same centre"), std::string::npos) << same;
  const std::string deep = message_of("0,0,0,0.1\n0.09,0,0,0.1\n");  // overlap 0.11 = 110 % of r
  EXPECT_NE(deep.find(":2:"), std::string::npos) << deep;
  EXPECT_NE(deep.find("110 %"), std::string::npos) << deep;
  EXPECT_EQ(message_of("0,0,0,0.1\n0.198,0,0,0.1\n"), "");  // touching: 1 % of r
  EXPECT_EQ(message_of("0,0,0,0.1\n0.16,0,0,0.1\n5,5,5,0.2\n"), "");  // 40 %: within the limit
  std::filesystem::remove(path);
}

TEST(IoPacking, CsvRoundTripIsExact) {
  const auto path = temp_file("round.csv");
  const Packing original = sample_packing();
  write_packing_csv(original, path);
  expect_identical(read_packing_text(path), original);
  std::filesystem::remove(path);
}

TEST(IoPacking, Hdf5RoundTripIsExact) {
  const auto path = temp_file("round.h5");
  const Packing original = sample_packing();
  save_packing(original, path);
  expect_identical(read_packing(path), original);
  std::filesystem::remove(path);
}

// A packing left under a flexible top wall keeps the wall's node offsets, so
// that the next stage starts with the wall on the grains (box_scenes.cpp).
TEST(IoPacking, Hdf5KeepsTheTopMembraneOffsets) {
  const auto path = temp_file("membrane.h5");
  Packing original = sample_packing();
  original.top_membrane_offsets = {1e-4, -2e-4, 3.5e-5, 0.0};
  save_packing(original, path);
  const Packing loaded = read_packing(path);
  expect_identical(loaded, original);
  EXPECT_EQ(loaded.top_membrane_offsets, original.top_membrane_offsets);
  save_packing(sample_packing(), path);  // a flat top: none
  EXPECT_TRUE(read_packing(path).top_membrane_offsets.empty());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fdcosim::dem
