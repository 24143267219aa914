// The DEM's scene registry (scene.hpp): one list of names, each scene found
// by its own, every other name refused with the choices; a scene asked to do
// what it cannot says how to run it instead; the keys every scene shares
// are read from the same place in each; and the triaxial scene starts from
// an imported packing as the box scenes do.
#include "dem_test_scenes.hpp"

#include <fdcosim/dem/io/particle_io.hpp>
#include <fdcosim/dem/scenes/scene.hpp>
#include <fdcosim/dem/scenes/triaxial_case.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace fdcosim::dem {
namespace {

casefile::CaseFile case_text(const std::string& text) { return casefile::CaseFile::parse(text, "case.toml"); }

std::string case_error(const std::function<void()>& read) {
  try {
    read();
  } catch (const casefile::CaseError& error) {
    return error.what();
  }
  return "";
}

TEST(SceneRegistry, EachNameIsFoundAndAnUnknownOneIsRefusedWithTheChoices) {
  const std::vector<std::string> names = scene_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "a name listed twice";
  for (const std::string& name : names)
    EXPECT_EQ(scene_of(case_text("[dem]\nscene = \"" + name + "\"\n")).name(), name);
  EXPECT_EQ(scene_of(case_text("[dem]\n")).name(), "deposition");  // the default
  const std::string message = case_error([] { scene_of(case_text("[dem]\nscene = \"pull_out\"\n")); });
  EXPECT_NE(message.find("dem.scene"), std::string::npos) << message;
  EXPECT_NE(message.find("pull_out"), std::string::npos) << message;
  for (const std::string& name : names) EXPECT_NE(message.find(name), std::string::npos) << message;
}

TEST(SceneRegistry, AStageIsMadeByTheSceneThatDeclaresItAndAnUnknownOneNamesThoseThereAre) {
  int declared = 0;
  for (const Scene* scene : scenes())
    for (const Scene::StageKind& kind : scene->stages()) {
      EXPECT_EQ(stage_version(kind.name), kind.version);
      EXPECT_TRUE(scene->runs_coupled()) << scene->name() << " makes a stage for a coupled run it cannot take part in";
      ++declared;
    }
  EXPECT_GE(declared, 1);
  try {
    stage_version("sample");
    FAIL() << "an unknown stage was given a version";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("\"packing\""), std::string::npos) << error.what();
  }
}

TEST(SceneRegistry, ASceneAskedForWhatItCannotDoSaysHowToRunIt) {
  const auto deposition = case_text("[dem]\nscene = \"deposition\"\n");
  const auto pullout = case_text("[dem]\nscene = \"pullout\"\n");
  const std::filesystem::path out = testing::fresh_temp_dir("scene_refusals");
  try {
    scene_of(deposition).run_coupled(deposition, {"ipc:///nowhere", {}}, out);
    FAIL() << "deposition took part in a coupled run";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("scene = \"pullout\""), std::string::npos) << error.what();
  }
  try {
    scene_of(pullout).run_alone(pullout, out);
    FAIL() << "the coupled pull-out ran alone";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("fdcosim run"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "a refused run wrote its folder";
}

// local_damping and timestep_safety are the integrator's: [dem] in every
// scene, the triaxial's too; the old place is refused naming the new one.
TEST(SceneKeys, TheIntegratorsKeysAreReadFromDemInEveryScene) {
  const std::string keys = "local_damping = 0.13\ntimestep_safety = 0.31\n";
  const SceneSettings box = read_scene_settings(case_text("[dem]\nscene = \"deposition\"\n" + keys));
  EXPECT_EQ(box.local_damping, 0.13);
  EXPECT_EQ(box.timestep_safety, 0.31);
  const TriaxialSettings triaxial = read_triaxial_settings(case_text("[dem]\nscene = \"triaxial\"\n" + keys));
  EXPECT_EQ(triaxial.local_damping, 0.13);
  EXPECT_EQ(triaxial.timestep_safety, 0.31);
  const std::string message = case_error(
      [] { read_triaxial_settings(case_text("[dem]\nscene = \"triaxial\"\n[dem.triaxial]\nlocal_damping = 0.1\n")); });
  EXPECT_NE(message.find("dem.triaxial.local_damping"), std::string::npos) << message;
  EXPECT_NE(message.find("[dem]"), std::string::npos) << message;
  const std::string seed = case_error(
      [] { read_triaxial_settings(case_text("[dem]\nscene = \"triaxial\"\n[dem.triaxial]\nseed = 3\n")); });
  EXPECT_NE(seed.find("[dem.packing]"), std::string::npos) << seed;
  const TriaxialSettings packing =
      read_triaxial_settings(case_text("[dem]\nscene = \"triaxial\"\n[dem.packing]\nporosity = 0.43\nseed = 7\n"));
  EXPECT_EQ(packing.porosity, 0.43);
  EXPECT_EQ(packing.seed, 7u);
}

// A sample made elsewhere (here: prepared, then written as the CSV a YADE or
// LIGGGHTS user would give) is consolidated and sheared as it is. The CSV
// holds 17 significant digits, which give every double back exactly, and the
// d50 the import estimates from the grains enters only a wall margin this
// test sets to 0: the run from the file is the run from the sample in
// memory, to the 10 digits summary.json prints (1e-9).
TEST(TriaxialCase, StartsFromAnImportedPackingAsItIs) {
  TriaxialSettings s;
  s.n_particles = 300;
  s.porosity = 0.44;  // a 5-d50 cell: the walls keep it looser than 0.41
  s.porosity_wall_margin = 0.0;
  s.final_axial_strain = 0.005;
  s.expansion_steps = 4000;
  s.threads = 1;
  const PreparedTriaxialSample sample = prepare_triaxial_sample(s);
  const TriaxialResult in_memory = run_triaxial_on(sample, s);

  const std::filesystem::path folder = testing::fresh_temp_dir("triaxial_import");
  std::filesystem::create_directories(folder);
  write_packing_csv(sample.packing, folder / "sample.csv");
  {
    std::ofstream toml(folder / "case.toml");
    toml << "[dem]\nscene = \"triaxial\"\nthreads = 1\n[dem.packing]\nfile = \"sample.csv\"\n"
            "[dem.triaxial]\nporosity_wall_margin = 0.0\nfinal_axial_strain = 0.005\n";
  }
  const casefile::CaseFile file = casefile::CaseFile::load(folder / "case.toml");
  ASSERT_EQ(scene_of(file).run_alone(file, folder / "out"), 0);
  std::ifstream summary_file(folder / "out" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  const double peak = summary.at("peak_friction_angle_deg").get<double>();
  EXPECT_NEAR(peak, in_memory.properties.peak_friction_angle_deg,
              1e-9 * std::abs(in_memory.properties.peak_friction_angle_deg));
  EXPECT_NEAR(summary.at("porosity_before_shear").get<double>(), in_memory.initial_porosity, 1e-9);
  EXPECT_EQ(summary.at("n_particles").get<double>(), double(sample.packing.size()));
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace fdcosim::dem
