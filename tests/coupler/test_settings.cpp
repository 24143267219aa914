// [case], [coupling], [output]: defaults, and errors that name the key, the
// value and what was expected.
#include <gtest/gtest.h>

#include "fdcosim/coupler/settings.hpp"

namespace fdcosim::coupler {
namespace {

casefile::Section root_of(const std::string& text) { return casefile::CaseFile::parse(text, "case.toml").root(); }

std::string error_of(const std::string& text) {
  try {
    const auto root = root_of(text);
    const auto settings = read_case_settings(root);
    read_coupling_settings(root, settings.has(protocol::Role::fe) && settings.has(protocol::Role::dem));
    validate_top_level(root);
  } catch (const casefile::CaseError& error) {
    return error.what();
  }
  return "";
}

TEST(Settings, DefaultsOfACoupledCase) {
  const auto root = root_of("[case]\nname = \"pullout\"\n[coupling]\nend_time = 0.5\n");
  const CaseSettings c = read_case_settings(root);
  EXPECT_EQ(c.participants, (std::vector<protocol::Role>{protocol::Role::fe, protocol::Role::dem}));
  EXPECT_EQ(c.output_dir, std::filesystem::path("results/pullout"));
  const CouplingSettings s = read_coupling_settings(root, true);
  EXPECT_EQ(s.scheme, Scheme::serial);
  EXPECT_DOUBLE_EQ(s.safety, 0.8);
  EXPECT_DOUBLE_EQ(*s.end_time, 0.5);
  EXPECT_FALSE(s.n_steps);
  EXPECT_DOUBLE_EQ(s.timeout, 5.0);
}

TEST(Settings, ErrorsNameKeyValueAndExpectation) {
  EXPECT_NE(error_of("[case]\nname=\"x\"\n[coupling]\nend_time=1\nscheme=\"jacobi\"\n").find("coupling.scheme"),
            std::string::npos);
  const std::string safety = error_of("[case]\nname=\"x\"\n[coupling]\nend_time=1\nsafety=2.5\n");
  EXPECT_NE(safety.find("coupling.safety = 2.5"), std::string::npos) << safety;
  const std::string unknown = error_of("[case]\nname=\"x\"\n[coupling]\nend_time=1\ntimestep=3\n");
  EXPECT_NE(unknown.find("coupling.timestep"), std::string::npos) << unknown;
  const std::string length = error_of("[case]\nname=\"x\"\n[coupling]\nscheme=\"parallel\"\naccept_lag_error=true\n");
  EXPECT_NE(length.find("coupling.end_time"), std::string::npos) << length;
  const std::string both = error_of("[case]\nname=\"x\"\n[coupling]\nend_time=1\nn_steps=10\n");
  EXPECT_NE(both.find("not both"), std::string::npos) << both;
  const std::string who = error_of("[case]\nname=\"x\"\nparticipants=[\"fe\",\"soil\"]\n");
  EXPECT_NE(who.find("case.participants"), std::string::npos) << who;
  const std::string typo = error_of("[case]\nname=\"x\"\nparticipants=[\"dem\"]\n[coupler]\nscheme=\"serial\"\n");
  EXPECT_NE(typo.find("coupler"), std::string::npos) << typo;
}

// A DEM-only scene needs no [coupling] at all.
TEST(Settings, SoloCaseNeedsNoCouplingSection) {
  EXPECT_EQ(error_of("[case]\nname=\"triaxial\"\nparticipants=[\"dem\"]\n[dem]\nx=1\n"), "");
}

}  // namespace
}  // namespace fdcosim::coupler
