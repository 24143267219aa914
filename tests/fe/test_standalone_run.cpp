// A standalone run end to end: case file -> fdcosim-fe run -> fe.h5 + fe.xdmf.
// The pipe, pulled at the leading end against a uniform axial surface shear
// (a dead load), must transmit the whole shear at the pulled face once the
// pull has stopped and the pipe has relaxed: pull force = tau P L within
// 1 % (equilibrium of the relaxed pipe). Profile snapshots are written when
// the leading end first reaches each requested displacement: within one
// step of pull (speed x dt, here < 1e-6 m) past it. The run's summary
// (fe_summary.json and /summary) holds the series' own peak and last
// displacement, the same numbers in both files.
#include <fdcosim/fe/fe_runs.hpp>

#include "h5_read.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace fdcosim::fe {
namespace {

using testing::read_attribute;

TEST(StandaloneRun, PulledPipeWritesSeriesProfilesAndFields) {
  const auto folder = std::filesystem::temp_directory_path() / ("fdcosim_fe_standalone_" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  {
    std::ofstream toml(folder / "case.toml");
    toml << R"([case]
name = "fe_standalone_test"
participants = ["fe"]
[fe.pipe]
length = 0.5
elements_around = 8
elements_along = 10
[fe.pull]
speed = 0.1
target_displacement = 0.001
[fe.loads]
axial_shear = -2000.0
ramp_time = 0.002
[fe.damping]
ratio = 1.0
[fe.run]
relaxed_tolerance = 1e-6
[fe.output]
profiles_at = [0.0005, 0.001]
)";
  }
  ::testing::internal::CaptureStdout();
  const int status = run_standalone(folder / "case.toml", folder / "out");
  ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(status, 0);
  ASSERT_TRUE(std::filesystem::exists(folder / "out" / "fe.xdmf"));
  const hid_t file = H5Fopen((folder / "out" / "fe.h5").string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const double perimeter = read_attribute(file, "/run", "outer_perimeter");
  EXPECT_NEAR(testing::read_dataset(file, "/series/pull_force").back() / (2000.0 * perimeter * 0.5), 1.0, 0.01);
  EXPECT_NEAR(read_attribute(file, "/profiles/0000", "leading_end_displacement"), 0.0005, 1e-6);
  EXPECT_NEAR(read_attribute(file, "/profiles/0001", "leading_end_displacement"), 0.001, 1e-6);
  EXPECT_GT(H5Lexists(file, "/profiles/0002/crown/axial_strain", H5P_DEFAULT), 0);  // the final snapshot
  EXPECT_GT(H5Lexists(file, "/fields/0002/displacement", H5P_DEFAULT), 0);
  std::ifstream json_file(folder / "out" / "fe_summary.json");
  const nlohmann::json summary = nlohmann::json::parse(json_file);
  const std::vector<double> force = testing::read_dataset(file, "/series/pull_force");
  EXPECT_EQ(summary.at("peak_pull_force_N").get<double>(), *std::max_element(force.begin(), force.end()));
  EXPECT_EQ(summary.at("final_leading_end_displacement_m").get<double>(),
            testing::read_dataset(file, "/series/leading_end_displacement").back());
  EXPECT_EQ(summary.at("peak_force_per_length_N_per_m").get<double>(), summary.at("peak_pull_force_N").get<double>() / 0.5);
  for (const char* key : {"peak_pull_force_N", "asce_eq15_force_per_length_N_per_m", "time_at_peak_s"})
    EXPECT_EQ(read_attribute(file, "/summary", key), summary.at(key).get<double>()) << key;
  EXPECT_EQ(read_attribute(file, "/summary/front_to_mid_strain", "ratio"),
            summary.at("front_to_mid_strain").at("ratio").get<double>());
  EXPECT_FALSE(summary.contains("initial_pressures_Pa"));  // a standalone run has no soil
  H5Fclose(file);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace fdcosim::fe
