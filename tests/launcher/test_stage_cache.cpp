// The stage cache reuses a stage only when every input that decides its
// result is unchanged, and never reuses a stage that did not complete.
#include "fdcosim/launcher/stage_cache.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

using namespace fdcosim::launcher;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path path = fs::temp_directory_path() / ("fdcosim_stage_cache_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::remove_all(path); fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};
}  // namespace

TEST(StageCache, KeyChangesWithEveryInput) {
  TempDir dir;
  const fs::path file = dir.path / "psd.csv";
  std::ofstream(file) << "0.01,50\n";
  StageInputs inputs{"packing", "fdcosim-dem", "1", {"[dem]\na = 1\n"}, {file}};
  const std::string key = stage_key(inputs);
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key, stage_key(inputs));  // deterministic

  StageInputs other_text = inputs;
  other_text.texts[0] = "[dem]\na = 2\n";
  EXPECT_NE(key, stage_key(other_text));
  StageInputs other_version = inputs;
  other_version.stage_version = "2";  // the solver declared a new format of the stage
  EXPECT_NE(key, stage_key(other_version));
  StageInputs other_producer = inputs;
  other_producer.producer = "fdcosim-fe";
  EXPECT_NE(key, stage_key(other_producer));
  StageInputs other_stage = inputs;
  other_stage.stage = "settle";
  EXPECT_NE(key, stage_key(other_stage));
  std::ofstream(file) << "0.01,60\n";
  EXPECT_NE(key, stage_key(inputs));  // the file's bytes count, not its name
  // Moving text from one field to the next is a different input.
  StageInputs split{"s", "p", "v", {"ab", "c"}, {}};
  StageInputs moved{"s", "p", "v", {"a", "bc"}, {}};
  EXPECT_NE(stage_key(split), stage_key(moved));
}

TEST(StageCache, OnlyCompletedStagesAreFound) {
  TempDir dir;
  StageCache cache(dir.path / "cache");
  StageInputs inputs{"packing", "fdcosim-dem", "1", {"x"}, {}};
  const std::string key = stage_key(inputs);
  EXPECT_FALSE(cache.find("packing", key));
  const fs::path work = cache.begin("packing", key);
  std::ofstream(work / "state.h5") << "data";
  EXPECT_FALSE(cache.find("packing", key)) << "a stage still being written must not be reused";
  const fs::path done = cache.commit("packing", key, inputs);
  auto found = cache.find("packing", key);
  ASSERT_TRUE(found);
  EXPECT_EQ(*found, done);
  EXPECT_TRUE(fs::is_regular_file(done / "state.h5"));
  EXPECT_FALSE(fs::exists(work));
  EXPECT_FALSE(cache.find("packing", "0000000000000000"));
  // The manifest records who made the stage and the version it declared.
  std::ifstream manifest(done / "manifest.txt");
  const std::string text((std::istreambuf_iterator<char>(manifest)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("producer fdcosim-dem\nstage_version 1\n"), std::string::npos) << text;
}
