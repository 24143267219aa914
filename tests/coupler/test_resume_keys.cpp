// Whether a case may resume a checkpoint: every key that changes the run
// must be as the checkpoint's case had it (named with both values when it
// is not); the keys that only say how to wait, where to listen, when to
// checkpoint, what to report and where to write may change.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "fdcosim/launcher/resume.hpp"

namespace fdcosim::launcher {
namespace {

namespace fs = std::filesystem;

class ResumeKeys : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("fdcosim-resume-keys-" + std::to_string(::getpid()));
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(folder_ / name) << text;
    return folder_ / name;
  }
  fs::path folder_;
};

const char* base_case =
    "[case]\nname = \"a\"\ndescription = \"one\"\n[coupling]\nend_time = 0.3\ntimeout = 5.0\n"
    "[dem.packing]\nseed = 3\n[checkpoint]\nevery_steps = 100\n";

TEST_F(ResumeKeys, TheSameCaseResumes) {
  EXPECT_TRUE(differing_case_keys(write("a.toml", base_case), write("b.toml", base_case)).empty());
}

TEST_F(ResumeKeys, AKeyThatChangesTheRunIsNamedWithBothValues) {
  std::string changed = base_case;
  changed.replace(changed.find("seed = 3"), 8, "seed = 4");
  changed += "[fe.pull]\nspeed = 0.1\n";
  const auto differing = differing_case_keys(write("a.toml", base_case), write("b.toml", changed));
  ASSERT_EQ(differing.size(), 2u);
  EXPECT_EQ(differing[0], "dem.packing.seed: was 3, now 4");
  EXPECT_EQ(differing[1], "fe.pull.speed: was (absent), now 0.1");
}

TEST_F(ResumeKeys, HowToWaitCheckpointReportAndWriteMayChange) {
  std::string changed = base_case;
  changed.replace(changed.find("timeout = 5.0"), 13, "timeout = 60.0");
  changed.replace(changed.find("every_steps = 100"), 17, "every_steps = 500");
  changed.replace(changed.find("\"one\""), 5, "\"two\"");
  changed += "[output]\ndir = \"elsewhere\"\n[report]\ncommand = \"x.py\"\n";
  EXPECT_TRUE(differing_case_keys(write("a.toml", base_case), write("b.toml", changed)).empty());
  EXPECT_FALSE(key_may_change_on_resume("coupling.end_time"));
  EXPECT_FALSE(key_may_change_on_resume("dem.threads")) << "the thread count changes the round-off";
}

TEST_F(ResumeKeys, TheDemsRankCountAndMpiLauncherMayChange) {
  // A run stopped on a cluster continues on fewer nodes, or with another
  // MPI: how the DEM is started, not what it computes.
  std::string before = base_case;
  before += "[dem]\nranks = 4\n";
  std::string after = base_case;
  after += "[dem]\nranks = 2\nmpiexec = \"mpiexec.openmpi\"\n";
  EXPECT_TRUE(differing_case_keys(write("a.toml", before), write("b.toml", after)).empty());
  EXPECT_TRUE(key_may_change_on_resume("dem.ranks"));
  EXPECT_TRUE(key_may_change_on_resume("dem.mpiexec"));
  EXPECT_FALSE(key_may_change_on_resume("dem.pull.ranks")) << "only [dem]'s own keys";
}

}  // namespace
}  // namespace fdcosim::launcher
