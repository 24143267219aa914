// Checkpoints of a coupled run between scripted peers (whose state is their
// vectors and their time t, written bit for bit): a run resumed from the
// checkpoint of step m must end with exactly the state of the run left
// alone, in every scheme, with lag compensation, and with a timestep change
// caused before the cut. Bitwise is the tolerance: the peers and
// the coupler redo the same IEEE operations on the same data, so any
// difference means a message that crossed the cut was lost, repeated or
// taken from the wrong step (the lagged schemes' crossing forces and
// positions are what the coupler's part holds).
#include <gtest/gtest.h>

#include <fstream>

#include "coupled_run.hpp"
#include "fdcosim/coupler/checkpoint_store.hpp"

namespace fdcosim::testing {
namespace {

using coupler::Scheme;
namespace fs = std::filesystem;

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("fdcosim-checkpoints-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

fs::path write_case(const fs::path& folder) {
  const fs::path file = folder / "case.toml";
  std::ofstream(file) << "[case]\nname = \"scripted\"\n\n[coupling]\nn_steps = 24\n";
  return file;
}

struct Plan {
  coupler::CouplingSettings coupling;
  PeerScript fe, dem;
};

CheckpointPlan every(std::uint64_t steps, const fs::path& root, const fs::path& case_file, unsigned keep = 10) {
  CheckpointPlan plan;
  plan.settings.every_steps = steps;
  plan.settings.keep = keep;
  plan.root = root;
  plan.case_file = case_file;
  return plan;
}

void expect_resume_equals_uninterrupted(const Plan& plan, std::uint64_t cut, const std::string& name) {
  const fs::path folder = fresh_folder(name);
  const fs::path case_file = write_case(folder);
  const CoupledRun whole =
      run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", every(5, folder / "whole", case_file));
  ASSERT_EQ(whole.failure, "");
  ASSERT_EQ(whole.fe.error, "");
  ASSERT_EQ(whole.dem.error, "");
  const std::vector<fs::path> written = coupler::complete_checkpoints(folder / "whole");
  ASSERT_EQ(written.size(), (plan.coupling.n_steps.value() - 1) / 5) << "one checkpoint every 5 steps";

  CheckpointPlan resume = every(5, folder / "resumed", case_file);
  resume.resume_from = folder / "whole" / coupler::checkpoint_folder_name(cut);
  const CoupledRun resumed = run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", resume);
  ASSERT_EQ(resumed.failure, "");
  ASSERT_EQ(resumed.fe.error, "");
  EXPECT_EQ(resumed.fe.steps, whole.fe.steps);
  EXPECT_EQ(resumed.fe.final_state, whole.fe.final_state);
  EXPECT_EQ(resumed.dem.final_state, whole.dem.final_state);
  // The steps after the cut took the same dt (the time line came back whole).
  ASSERT_EQ(resumed.fe.dts.size(), whole.fe.dts.size() - cut);
  EXPECT_TRUE(std::equal(resumed.fe.dts.begin(), resumed.fe.dts.end(), whole.fe.dts.begin() + cut));
  // The resumed run goes on writing its own checkpoints after the cut.
  EXPECT_EQ(coupler::complete_checkpoints(folder / "resumed").size(), (plan.coupling.n_steps.value() - 1) / 5 - cut / 5);
  fs::remove_all(folder);
}

Plan plan_for(Scheme scheme, bool compensated = false) {
  Plan plan;
  plan.coupling = test_coupling(scheme);
  plan.coupling.n_steps = 24;
  plan.coupling.lag_compensation = compensated;
  return plan;
}

TEST(Checkpoints, ResumedSerialRunEqualsTheRunLeftAlone) { expect_resume_equals_uninterrupted(plan_for(Scheme::serial), 10, "serial"); }

TEST(Checkpoints, ResumedParallelRunGetsTheForcesThatCrossedTheCut) {
  expect_resume_equals_uninterrupted(plan_for(Scheme::parallel), 10, "parallel");
  expect_resume_equals_uninterrupted(plan_for(Scheme::parallel, true), 15, "parallel-compensated");
}

TEST(Checkpoints, ResumedPipelinedRunGetsTheForcesAndPositionsThatCrossedTheCut) {
  expect_resume_equals_uninterrupted(plan_for(Scheme::pipelined), 5, "pipelined");
  expect_resume_equals_uninterrupted(plan_for(Scheme::pipelined, true), 20, "pipelined-compensated");
}

TEST(Checkpoints, ATimestepChangeCausedBeforeTheCutComesBackWithTheCouplersPart) {
  Plan before = plan_for(Scheme::serial);
  before.dem.fault = Fault::shrink_dt;
  before.dem.fault_step = 3;  // caused before the cut at 10: the coupler's part holds it
  expect_resume_equals_uninterrupted(before, 10, "dt-before");
}

// A change caused after the cut is caused again by the resumed solver; the
// coupler applies it from the first step nobody has begun, which depends on
// how far each solver got (in two runs left alone too), so only its
// arrival is checked here, not the step it takes effect at.
TEST(Checkpoints, ATimestepChangeCausedAfterTheCutIsCausedAgain) {
  const fs::path folder = fresh_folder("dt-after");
  const fs::path case_file = write_case(folder);
  Plan plan = plan_for(Scheme::serial);
  plan.dem.fault = Fault::shrink_dt;
  plan.dem.fault_step = 12;
  ASSERT_EQ(run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", every(5, folder / "whole", case_file))
                .failure,
            "");
  CheckpointPlan resume = every(5, folder / "resumed", case_file);
  resume.resume_from = folder / "whole" / coupler::checkpoint_folder_name(10);
  const CoupledRun resumed = run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", resume);
  ASSERT_EQ(resumed.failure, "");
  ASSERT_FALSE(resumed.fe.dts.empty());
  EXPECT_EQ(resumed.fe.dts.front(), resumed.fe.dts.back() * 2.0) << "the DEM's halved stable step reached the FE";
  fs::remove_all(folder);
}

TEST(Checkpoints, KeepsTheNewestAndFindsTheNewestIntactOne) {
  const fs::path folder = fresh_folder("keep");
  const fs::path case_file = write_case(folder);
  Plan plan = plan_for(Scheme::serial);
  const CoupledRun run =
      run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", every(5, folder / "c", case_file, 2));
  ASSERT_EQ(run.failure, "");
  const std::vector<fs::path> kept = coupler::complete_checkpoints(folder / "c");
  ASSERT_EQ(kept.size(), 2u) << "keep = 2";
  EXPECT_EQ(kept[0].filename(), coupler::checkpoint_folder_name(20));
  EXPECT_EQ(kept[1].filename(), coupler::checkpoint_folder_name(15));

  const coupler::CheckpointManifest manifest = coupler::read_checkpoint_manifest(kept[0]);
  EXPECT_EQ(manifest.step, 20u);
  EXPECT_EQ(manifest.parts.at("fe").front().name, "fe_state.bin");
  EXPECT_EQ(coupler::verify_checkpoint(kept[0], manifest), "");
  EXPECT_EQ(coupler::find_resume_point(folder / "c").folder, kept[0]);

  // One flipped byte: the CRC-32 finds it, and the checkpoint before is used.
  {
    std::fstream file(kept[0] / "fe_state.bin", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(3);
    file.put('\x5a');
  }
  coupler::ResumePoint point = coupler::find_resume_point(folder / "c");
  EXPECT_EQ(point.folder, kept[1]);
  ASSERT_EQ(point.skipped.size(), 1u);
  EXPECT_NE(point.skipped[0].find("fe_state.bin fails its checksum"), std::string::npos) << point.skipped[0];

  // A truncated file: its size says so.
  fs::resize_file(kept[1] / "dem_state.bin", 4);
  EXPECT_THROW(
      {
        try {
          coupler::find_resume_point(folder / "c");
        } catch (const coupler::CheckpointError& error) {
          EXPECT_NE(std::string(error.what()).find("truncated"), std::string::npos) << error.what();
          throw;
        }
      },
      coupler::CheckpointError);
  fs::remove_all(folder);
}

TEST(Checkpoints, AnotherFormatIsRefusedNamingBoth) {
  const fs::path folder = fresh_folder("format");
  const fs::path case_file = write_case(folder);
  Plan plan = plan_for(Scheme::serial);
  ASSERT_EQ(run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", every(5, folder / "c", case_file))
                .failure,
            "");
  const fs::path newest = coupler::complete_checkpoints(folder / "c").front();
  std::ifstream in(newest / "manifest.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("\"format\": 1"), 11, "\"format\": 99");
  std::ofstream(newest / "manifest.json") << text;
  try {
    coupler::find_resume_point(folder / "c");
    FAIL() << "a checkpoint of format 99 was accepted";
  } catch (const coupler::CheckpointFormatError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("format 99"), std::string::npos) << what;
    EXPECT_NE(what.find("reads format " + std::to_string(coupler::checkpoint_format)), std::string::npos) << what;
  }
  fs::remove_all(folder);
}

// By wall time: a checkpoint at the first step begun every_seconds after the
// last, and a resume from whichever steps they fell on equals the run it
// was taken from (the scripted peers have no round-off that the steps of
// the checkpoints could change).
TEST(Checkpoints, ByWallTimeTheyFallOnSomeStepsAndResumeAsWell) {
  const fs::path folder = fresh_folder("seconds");
  const fs::path case_file = write_case(folder);
  Plan plan = plan_for(Scheme::parallel);
  plan.fe.step_seconds = 0.002;  // 24 steps of at least 2 ms
  CheckpointPlan by_time;
  by_time.settings.every_seconds = 0.01;
  by_time.settings.keep = 100;
  by_time.root = folder / "whole";
  by_time.case_file = case_file;
  const CoupledRun whole = run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", by_time);
  ASSERT_EQ(whole.failure, "");
  const std::vector<fs::path> written = coupler::complete_checkpoints(folder / "whole");
  // At most one per 10 ms of the run (and one per step at most).
  ASSERT_GE(written.size(), 2u) << "at least 48 ms of run, one checkpoint every 10 ms";
  ASSERT_LE(double(written.size()), whole.seconds / 0.01 + 1.0);
  CheckpointPlan resume = by_time;
  resume.root = folder / "resumed";
  resume.resume_from = written.back();  // the oldest
  const CoupledRun resumed = run_coupled(Transport::inproc, plan.coupling, plan.fe, plan.dem, "", resume);
  ASSERT_EQ(resumed.failure, "");
  EXPECT_EQ(resumed.fe.final_state, whole.fe.final_state);
  fs::remove_all(folder);
}

}  // namespace
}  // namespace fdcosim::testing
