// The case reader turns every kind of bad input into one error that names the
// file, the dotted key, the value and what was expected: an unknown key, a
// wrong type, a value out of range and a missing required key.
#include "fdcosim/case/case_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace fdcosim::casefile;

namespace {

// The CaseError message thrown by `action`, or "" if none was thrown.
template <class Action>
std::string error_of(Action&& action) {
  try {
    action();
  } catch (const CaseError& error) {
    return error.what();
  }
  return "";
}

const char* const example = R"(
[case]
name = "demo"
participants = ["fe", "dem"]

[dem]
particle_modulus = 150e6
friction_angle = 45
psd = [[0.005, 0.0], [0.0075, 50.0], [0.010, 100.0]]

[dem.servo]
target_stress = 5600.0
)";

}  // namespace

TEST(CaseReader, ReadsValuesWithUnitsAndDefaults) {
  auto file = CaseFile::parse(example, "case.toml");
  auto dem = file.root().section("dem");
  EXPECT_EQ(dem.number("particle_modulus", 1.0, positive(), "Pa"), 150e6);
  // An integer literal is accepted where a number is expected.
  EXPECT_EQ(dem.number("friction_angle", 0.0, between(0, 90), "deg"), 45.0);
  EXPECT_EQ(dem.number("density", 2720.0, positive(), "kg/m^3"), 2720.0);
  auto psd = dem.table("psd", {}, 2, "diameter m, percent passing");
  ASSERT_EQ(psd.size(), 3u);
  EXPECT_EQ(psd[1][1], 50.0);
  auto servo = dem.optional_section("servo");
  ASSERT_TRUE(servo.has_value());
  EXPECT_EQ(servo->path(), "dem.servo");
  EXPECT_EQ(servo->required_number("target_stress", positive(), "Pa"), 5600.0);
  EXPECT_FALSE(dem.optional_section("walls").has_value());
  EXPECT_NO_THROW(servo->finish());
  EXPECT_NO_THROW(dem.finish());
  auto participants = file.root().section("case").texts("participants", {}, {"fe", "dem"}, "");
  EXPECT_EQ(participants, (std::vector<std::string>{"fe", "dem"}));
}

TEST(CaseReader, OutOfRangeNamesKeyValueAndExpectation) {
  auto file = CaseFile::parse("[fe.pipe]\nouter_diameter = -0.1\n", "case.toml");
  auto pipe = file.root().section("fe").section("pipe");
  const std::string message =
      error_of([&] { pipe.number("outer_diameter", 0.1143, positive(), "outside diameter, m"); });
  EXPECT_NE(message.find("case.toml"), std::string::npos) << message;
  EXPECT_NE(message.find("fe.pipe.outer_diameter"), std::string::npos) << message;
  EXPECT_NE(message.find("-0.1"), std::string::npos) << message;
  EXPECT_NE(message.find("> 0"), std::string::npos) << message;
  EXPECT_NE(message.find("outside diameter"), std::string::npos) << message;
}

TEST(CaseReader, WrongTypeIsAnError) {
  auto file = CaseFile::parse("[dem]\nparticle_modulus = \"soft\"\nrolling = 1\n", "case.toml");
  auto dem = file.root().section("dem");
  const std::string as_number = error_of([&] { dem.number("particle_modulus", 1.0, positive(), ""); });
  EXPECT_NE(as_number.find("dem.particle_modulus = \"soft\""), std::string::npos) << as_number;
  const std::string as_bool = error_of([&] { dem.boolean("rolling", true, ""); });
  EXPECT_NE(as_bool.find("true or false"), std::string::npos) << as_bool;
  // An integer is not silently read from a fractional number.
  auto frac = CaseFile::parse("n = 2.5\n", "c.toml");
  EXPECT_NE(error_of([&] { frac.root().integer("n", 1, 1, 10, ""); }).find("an integer"), std::string::npos);
}

TEST(CaseReader, MissingRequiredKeyAndSection) {
  auto file = CaseFile::parse("[fe]\n", "case.toml");
  auto fe = file.root().section("fe");
  const std::string key = error_of([&] { fe.required_number("length", positive(), "pipe length, m"); });
  EXPECT_NE(key.find("missing required key fe.length"), std::string::npos) << key;
  const std::string section = error_of([&] { file.root().section("dem"); });
  EXPECT_NE(section.find("missing required section [dem]"), std::string::npos) << section;
}

TEST(CaseReader, UnknownKeyIsReportedByFinish) {
  auto file = CaseFile::parse("[fe.pipe]\nlenght = 3.85\nlength = 3.85\n", "case.toml");
  auto pipe = file.root().section("fe").section("pipe");
  pipe.number("length", 1.0, positive(), "m");
  const std::string message = error_of([&] { pipe.finish(); });
  EXPECT_NE(message.find("fe.pipe.lenght = 3.85"), std::string::npos) << message;
  EXPECT_EQ(message.find("fe.pipe.length "), std::string::npos) << message;
  // A key read through another Section object of the same table counts as read.
  auto again = file.root().section("fe").section("pipe");
  again.skip({"lenght"});
  EXPECT_NO_THROW(pipe.finish());
}

TEST(CaseReader, TextMustBeOneOfTheAllowedNames) {
  auto file = CaseFile::parse("[fe.material]\nlaw = \"kondnr\"\n", "case.toml");
  auto material = file.root().section("fe").section("material");
  const std::string message =
      error_of([&] { material.text("law", "linear_elastic", {"linear_elastic", "kondner"}, "pipe law"); });
  EXPECT_NE(message.find("\"kondnr\""), std::string::npos) << message;
  EXPECT_NE(message.find("one of \"linear_elastic\", \"kondner\""), std::string::npos) << message;
}

TEST(CaseReader, ArraySizeIsChecked) {
  auto file = CaseFile::parse("gravity = [0.0, -9.81]\n", "case.toml");
  const std::string message = error_of([&] { file.root().numbers("gravity", {}, 3, "m/s^2"); });
  EXPECT_NE(message.find("an array of 3 numbers"), std::string::npos) << message;
}

TEST(CaseReader, SyntaxErrorGivesLineAndColumn) {
  const std::string message = error_of([&] { CaseFile::parse("[dem]\nx = = 1\n", "case.toml"); });
  EXPECT_NE(message.find("case.toml:2:"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid TOML"), std::string::npos) << message;
}

TEST(CaseReader, LoadsAFolderAndResolvesRelativePaths) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() / "fdcosim_case_reader_test";
  fs::create_directories(folder);
  std::ofstream(folder / "case.toml") << "[dem]\npacking = \"packing.h5\"\n";
  auto file = CaseFile::load(folder);
  EXPECT_EQ(file.resolve("packing.h5"), fs::absolute(folder) / "packing.h5");
  EXPECT_NE(error_of([&] { CaseFile::load(folder / "nothing"); }).find("no such file or folder"),
            std::string::npos);
  fs::remove_all(folder);
}

// A case written elsewhere (the launcher's resolved case in the output
// folder) keeps resolving its relative paths against the original case's
// folder through [case] base_dir, and [case] finish() accepts the key.
TEST(CaseReader, BaseDirIsWhereRelativePathsResolve) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() / "fdcosim_case_reader_base_dir";
  fs::create_directories(folder / "run");
  std::ofstream(folder / "run" / "case.toml") << "[case]\nname = \"x\"\nbase_dir = \"/data/cases/x\"\n";
  auto absolute = CaseFile::load(folder / "run");
  EXPECT_EQ(absolute.resolve("packing.h5"), fs::path("/data/cases/x/packing.h5"));
  EXPECT_EQ(absolute.resolve("/abs/p.csv"), fs::path("/abs/p.csv"));
  const auto case_section = absolute.root().section("case");
  case_section.text("name", "", {}, "case name");
  EXPECT_NO_THROW(case_section.finish());

  std::ofstream(folder / "run" / "rel.toml") << "[case]\nbase_dir = \"..\"\n";
  auto relative = CaseFile::load(folder / "run" / "rel.toml");
  EXPECT_EQ(relative.resolve("x.csv"), (fs::absolute(folder) / "x.csv").lexically_normal());
  const std::string message = error_of([&] { CaseFile::parse("[case]\nbase_dir = 3\n", "case.toml"); });
  EXPECT_NE(message.find("case.base_dir = 3: expected a folder name"), std::string::npos) << message;
  fs::remove_all(folder);
}

TEST(CaseReader, CanonicalTextIgnoresFormattingButNotValues) {
  // The stage cache reuses a saved stage only when its inputs are unchanged:
  // comments, spacing and key order must not matter; any value must.
  auto a = CaseFile::parse("[dem]\nb = 2\na = 1.5 # comment\n[dem.servo]\nt = 5600.0\n", "a.toml");
  auto b = CaseFile::parse("[dem]\na=1.5\n\nb = 2\n[dem.servo]\nt=5600.0\n", "b.toml");
  auto c = CaseFile::parse("[dem]\na = 1.5\nb = 3\n[dem.servo]\nt = 5600.0\n", "c.toml");
  EXPECT_EQ(a.root().section("dem").canonical_text(), b.root().section("dem").canonical_text());
  EXPECT_NE(a.root().section("dem").canonical_text(), c.root().section("dem").canonical_text());
}

TEST(CaseReader, CanonicalTextLeavesOutTheKeysNamed) {
  // Keys that decide how a solver is started, not what it computes
  // (dem.ranks), are left out of a stage's key, in the section and below.
  auto a = CaseFile::parse("[dem]\nb = 2\nranks = 4\n[dem.servo]\nt = 5600.0\nn = 1\n", "a.toml");
  auto b = CaseFile::parse("[dem]\nb = 2\n[dem.servo]\nt = 5600.0\nn = 2\n", "b.toml");
  const std::vector<std::string> leaving_out = {"dem.ranks", "dem.servo.n", "fe.ranks", "dem.no.such"};
  EXPECT_EQ(a.root().section("dem").canonical_text(leaving_out), b.root().section("dem").canonical_text(leaving_out));
  EXPECT_NE(a.root().section("dem").canonical_text(), b.root().section("dem").canonical_text());
  EXPECT_EQ(a.root().section("dem").section("servo").canonical_text({"dem.servo.n"}),
            b.root().section("dem").section("servo").canonical_text({"dem.servo.n"}));
  EXPECT_NE(a.root().section("dem").canonical_text({"dem.ranks"}), b.root().section("dem").canonical_text({"dem.ranks"}))
      << "only the keys named";
}
