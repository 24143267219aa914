// [ensemble]: a case run over several packing seeds. Its reading refuses,
// naming the key and the value, what would make the runs ill-defined (no
// seed, a fractional or negative or repeated seed, a missing report tool),
// and an override of the seed makes the case one run of one packing (what
// a study or a calibration of single packings does).
#include "fdcosim/launcher/ensemble.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace fdcosim;
using namespace fdcosim::launcher;
namespace fs = std::filesystem;

namespace {

struct Tools {
  fs::path dir = fs::temp_directory_path() / "fdcosim_test_ensemble_tools";
  Tools() {
    fs::create_directories(dir);
    std::ofstream(dir / "ensemble_report.py") << "# stand-in\n";
  }
};

casefile::CaseFile case_with(const std::string& ensemble) {
  return casefile::CaseFile::parse("[case]\nname = \"e\"\n[ensemble]\n" + ensemble, "case.toml");
}

std::string error_of(const std::string& ensemble, const Tools& tools) {
  try {
    read_ensemble(case_with(ensemble).root(), tools.dir, {});
  } catch (const casefile::CaseError& error) {
    return error.what();
  }
  return "";
}

const std::string report = "report = \"ensemble_report.py {results} --case-name {case}\"\n";

}  // namespace

TEST(Ensemble, ReadsTheSeedsInOrderAndTheReport) {
  Tools tools;
  const auto plan = read_ensemble(case_with("seeds = [3, 1, 2]\n" + report).root(), tools.dir, {});
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->seeds, (std::vector<long long>{3, 1, 2}));
  EXPECT_EQ(plan->report.program, tools.dir / "ensemble_report.py");
  EXPECT_EQ(plan->report.args, (std::vector<std::string>{"{results}", "--case-name", "{case}"}));
  EXPECT_EQ(ensemble_run_folder("out", 3), fs::path("out/seed-3"));
}

TEST(Ensemble, ACaseWithoutItIsOneRun) {
  Tools tools;
  EXPECT_FALSE(read_ensemble(casefile::CaseFile::parse("[case]\nname = \"e\"\n", "case.toml").root(), tools.dir, {}));
}

TEST(Ensemble, AnOverriddenSeedIsOneRunOfThatPacking) {
  Tools tools;
  const casefile::CaseFile file = case_with("seeds = [1, 2]\n" + report);
  EXPECT_FALSE(read_ensemble(file.root(), tools.dir, {parse_override("dem.packing.seed=7")}));
  EXPECT_TRUE(read_ensemble(file.root(), tools.dir, {parse_override("dem.packing.porosity=0.4")}));
}

TEST(Ensemble, BadSeedsAreNamedWithTheirValue) {
  Tools tools;
  EXPECT_NE(error_of("seeds = []\n" + report, tools).find("ensemble.seeds"), std::string::npos);
  const std::string fractional = error_of("seeds = [1, 2.5]\n" + report, tools);
  EXPECT_NE(fractional.find("ensemble.seeds"), std::string::npos) << fractional;
  EXPECT_NE(fractional.find("whole numbers"), std::string::npos) << fractional;
  EXPECT_NE(error_of("seeds = [1, -2]\n" + report, tools).find("ensemble.seeds"), std::string::npos);
  const std::string twice = error_of("seeds = [1, 2, 1]\n" + report, tools);
  EXPECT_NE(twice.find("1 is given twice"), std::string::npos) << twice;
  EXPECT_NE(error_of("report = \"ensemble_report.py {results}\"\n", tools).find("ensemble.seeds"), std::string::npos);
}

TEST(Ensemble, ItsReportAndUnknownKeysAreChecked) {
  Tools tools;
  const std::string missing = error_of("seeds = [1]\nreport = \"no_such_tool.py {results}\"\n", tools);
  EXPECT_NE(missing.find("ensemble.report"), std::string::npos) << missing;
  EXPECT_NE(missing.find("no_such_tool.py"), std::string::npos) << missing;
  EXPECT_NE(error_of("seeds = [1]\n" + report + "seed = 3\n", tools).find("ensemble.seed"), std::string::npos);
}
