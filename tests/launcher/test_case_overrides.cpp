// `--set KEY=VALUE` overrides of a case (case_overrides.hpp): the form of an
// override is checked by the launcher, the case with them keeps resolving its
// relative paths against the original folder, an error of a reader that names
// an overridden key names the override, and the stage cache sees exactly the
// overrides of the sections a stage is keyed on.
#include "fdcosim/launcher/case_overrides.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "fdcosim/launcher/stage_pipeline.hpp"

using namespace fdcosim;
using namespace fdcosim::launcher;
namespace fs = std::filesystem;

namespace {

// The pull-out's shape: one packing stage keyed on the DEM sections, the pipe
// material outside its key, a packing file relative to the case folder.
const char* const staged_case = R"(
[case]
name = "variant"
stages = ["packing"]

[stages.packing]
solver = "dem"
keyed_on = ["dem.soil", "dem.packing"]

[dem.soil]
friction_angle = 45.0
[dem.packing]
seed = 1
porosity = 0.41
file = "grains.csv"

[fe.material]
law = "linear_elastic"
[fe.pull]
speed = 0.02
)";

struct CaseFolder {
  fs::path dir = fs::temp_directory_path() /
                 ("fdcosim_case_overrides_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  CaseFolder() {
    fs::remove_all(dir);
    fs::create_directories(dir / "case");
    std::ofstream(dir / "case" / "case.toml") << staged_case;
  }
  ~CaseFolder() { fs::remove_all(dir); }

  ResolvedCase resolved(const std::vector<std::string>& arguments) const {
    std::vector<CaseOverride> overrides;
    for (const auto& argument : arguments) overrides.push_back(parse_override(argument));
    return ResolvedCase(dir / "case", overrides);
  }

  /// The keys of the stages prepared from `file`, and how many stages ran.
  std::pair<std::string, int> stage_args(const casefile::CaseFile& file) const {
    int runs = 0;
    const auto run = [&](const StagePlan&, const std::vector<std::string>&, const fs::path&) {
      ++runs;
      return 0;
    };
    std::ostringstream log;
    const auto prepared = prepare_stages(file, read_stage_plans(file.root()), StageCache(dir / "cache"),
                                         [](const StagePlan&) { return "1"; }, run, false, log);
    return {prepared.solver_args.at(1), runs};
  }
};

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::exception& error) {
    return error.what();
  }
  return "";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

// A VALUE is TOML; a bare word that is no TOML value is a string.
TEST(CaseOverrides, ValuesAreTomlAndABareWordIsAString) {
  EXPECT_EQ(parse_override("fe.pull.speed=0.01").value, "0.01");
  EXPECT_EQ(parse_override("fe.material.law=\"kondner\"").value, "\"kondner\"");
  EXPECT_EQ(parse_override("fe.material.law=kondner").value, "\"kondner\"");
  EXPECT_EQ(parse_override("coupling.trace=true").value, "true");
  EXPECT_EQ(parse_override("dem.box.size=[1.0, 0.5, 0.5]").key, "dem.box.size");
  EXPECT_EQ(parse_override("dem.packing.seed=7").value, "7");
  EXPECT_EQ(describe_overrides({parse_override("fe.material.law=kondner"), parse_override("fe.pull.speed=0.01")}),
            "fe.material.law = \"kondner\", fe.pull.speed = 0.01");
}

// A malformed --set names the argument and the form expected, before any case is read.
TEST(CaseOverrides, MalformedArgumentsNameTheArgumentAndTheForm) {
  const std::string no_equals = error_of([] { parse_override("fe.pull.speed"); });
  EXPECT_NE(no_equals.find("--set fe.pull.speed: no '=' in it"), std::string::npos) << no_equals;
  EXPECT_NE(no_equals.find("expected --set KEY=VALUE"), std::string::npos) << no_equals;
  const std::string empty_key = error_of([] { parse_override("=0.01"); });
  EXPECT_NE(empty_key.find("--set =0.01: the key is empty"), std::string::npos) << empty_key;
  const std::string bad_path = error_of([] { parse_override("fe..speed=1"); });
  EXPECT_NE(bad_path.find("not a dotted path"), std::string::npos) << bad_path;
  const std::string empty_value = error_of([] { parse_override("fe.pull.speed="); });
  EXPECT_NE(empty_value.find("the value is empty"), std::string::npos) << empty_value;
  const std::string broken_array = error_of([] { parse_override("dem.box.size=[1.0, 2.0"); });
  EXPECT_NE(broken_array.find("is not a TOML value"), std::string::npos) << broken_array;
}

// The case with its overrides replaces and adds keys (creating tables), is
// written as case.toml into the run folder, and resolves relative paths
// against the ORIGINAL case folder, written or read in memory.
TEST(CaseOverrides, ResolvedCaseIsWrittenAndKeepsRelativePaths) {
  CaseFolder folder;
  const ResolvedCase resolved =
      folder.resolved({"fe.material.law=kondner", "fe.pull.speed=0.01", "fe.damping.local=0.1"});
  const fs::path written = resolved.file_for(folder.dir / "run");
  EXPECT_EQ(written, fs::absolute(folder.dir / "run" / "case.toml"));
  const std::string text = read_text(written);
  EXPECT_NE(text.find("--set fe.material.law=kondner --set fe.pull.speed=0.01"), std::string::npos) << text;
  for (const casefile::CaseFile& file : {casefile::CaseFile::load(written), resolved.read()}) {
    const auto fe = file.root().section("fe");
    EXPECT_EQ(fe.section("material").text("law", "", {}, ""), "kondner");
    EXPECT_EQ(fe.section("pull").number("speed", 0.0, casefile::positive(), ""), 0.01);
    EXPECT_EQ(fe.section("damping").number("local", 0.0, casefile::positive(), ""), 0.1);
    EXPECT_EQ(file.resolve("grains.csv"), fs::absolute(folder.dir / "case" / "grains.csv"));
  }
  // Without overrides the original file is what runs; nothing is written.
  const ResolvedCase plain = folder.resolved({});
  EXPECT_EQ(plain.file_for(folder.dir / "plain"), fs::absolute(folder.dir / "case" / "case.toml"));
  EXPECT_FALSE(fs::exists(folder.dir / "plain"));
  // The resolved case never overwrites the original one.
  const std::string own_folder = error_of([&] { resolved.file_for(folder.dir / "case"); });
  EXPECT_NE(own_folder.find("would overwrite"), std::string::npos) << own_folder;
}

// The case as run reads like the case as written: numbers in their shortest
// exact form (toml++ alone writes 0.41 as 0.40999999999999998), same values.
TEST(CaseOverrides, ResolvedCaseWritesNumbersAsTheyWereWritten) {
  CaseFolder folder;
  const ResolvedCase resolved = folder.resolved({"fe.pull.speed=1e-3", "dem.box.size=[3.85, 0.5, 0.5]"});
  const std::string text = read_text(resolved.file_for(folder.dir / "run"));
  EXPECT_NE(text.find("porosity = 0.41\n"), std::string::npos) << text;
  EXPECT_NE(text.find("friction_angle = 45.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("speed = 0.001\n"), std::string::npos) << text;
  EXPECT_NE(text.find("size = [ 3.85, 0.5, 0.5 ]"), std::string::npos) << text;
  const auto packing = resolved.read().root().section("dem").section("packing");
  EXPECT_EQ(packing.number("porosity", 0.0, casefile::positive(), ""), 0.41);
}

// A key below a value, or a value in place of a whole table, names the override.
TEST(CaseOverrides, ATableThatCannotTakeTheKeyNamesTheOverride) {
  CaseFolder folder;
  const std::string below_value = error_of([&] { folder.resolved({"fe.pull.speed.x=1"}); });
  EXPECT_NE(below_value.find("--set fe.pull.speed.x=1: fe.pull.speed is a number in the case, not a table"),
            std::string::npos)
      << below_value;
  const std::string whole_table = error_of([&] { folder.resolved({"fe.pull=1"}); });
  EXPECT_NE(whole_table.find("--set fe.pull=1: fe.pull is the table [fe.pull]"), std::string::npos) << whole_table;
}

// A reader's error that names an overridden key (or a table the override made)
// is repeated naming the override, without the file name; others are not.
TEST(CaseOverrides, AReadersErrorNamingTheKeyNamesTheOverride) {
  const std::vector<CaseOverride> overrides = {parse_override("fe.pull.sped=0.01"), parse_override("fe.materal.law=x")};
  EXPECT_EQ(blame_override("fdcosim-fe: error: /tmp/run/case.toml: unknown key fe.pull.sped = 0.01: not a key of "
                           "[fe.pull] (misspelt, or not used by this scene)",
                           overrides),
            std::optional<std::string>("--set fe.pull.sped=0.01: unknown key fe.pull.sped = 0.01: not a key of "
                                       "[fe.pull] (misspelt, or not used by this scene)"));
  const auto new_table = blame_override("case.toml: unknown key fe.materal = a table: not a key of [fe]", overrides);
  ASSERT_TRUE(new_table);
  EXPECT_EQ(new_table->rfind("--set fe.materal.law=x: ", 0), 0u) << *new_table;
  EXPECT_FALSE(blame_override("case.toml: fe.pipe.outer_diameter = -0.1: expected a number > 0", overrides));
  EXPECT_FALSE(blame_override("case.toml: missing required section [fe.pull]", overrides));
}

// The stage cache key sees an override of a keyed-on section (a new seed is
// a new packing) and nothing else: the Kondner pipe reuses the packing made
// without overrides.
TEST(CaseOverrides, StageKeySeesOnlyOverridesOfKeyedSections) {
  CaseFolder folder;
  const auto [baseline, baseline_runs] = folder.stage_args(folder.resolved({}).read());
  EXPECT_EQ(baseline_runs, 1);
  const auto [kondner, kondner_runs] =
      folder.stage_args(folder.resolved({"fe.material.law=kondner", "fe.pull.speed=0.01"}).read());
  EXPECT_EQ(kondner_runs, 0) << "fe.material is not in keyed_on: the packing must be reused";
  EXPECT_EQ(kondner, baseline);
  const auto [reseeded, reseeded_runs] = folder.stage_args(folder.resolved({"dem.packing.seed=2"}).read());
  EXPECT_EQ(reseeded_runs, 1) << "dem.packing is keyed on: another seed is another packing";
  EXPECT_NE(reseeded, baseline);
}
