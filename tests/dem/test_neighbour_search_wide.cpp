// The neighbour search against a brute-force search, for narrow and wide
// gradings (neighbour_search.hpp: cells of 2 r_max + skin, or a third of
// that when r_max >= 4 r_min).
// Physics checked: no contact is missed and none is listed twice. The pair
// list must hold exactly the pairs closer than r_i + r_j + skin, each once
// (i < j); the brute force tests all N (N − 1) / 2 pairs. Exact: the same
// distance test on the same numbers, so the lists must be equal.
#include <fdcosim/dem/engine/material.hpp>
#include <fdcosim/dem/engine/neighbour_search.hpp>
#include <fdcosim/dem/engine/particles.hpp>

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>

namespace fdcosim::dem {
namespace {

// A dense random cloud in a 0.2 m cube: radii spread uniformly between
// r_min and ratio × r_min, as many as fill about 40 % of it, overlapping.
ParticleStore random_cloud(double r_min, double ratio, unsigned seed) {
  MaterialTable materials;
  const std::uint16_t soil = materials.add({"soil", 150e6, 2720.0});
  ParticleStore particles;
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double solid = 0.0;
  const double side = 0.2;
  while (solid < 0.4 * side * side * side) {
    const double r = r_min * (1.0 + (ratio - 1.0) * unit(random));
    particles.add_sphere(Vec3(side * unit(random), side * unit(random), side * unit(random)), r, soil, materials);
    solid += 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  }
  return particles;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> brute_force(const ParticleStore& p, double skin) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j] + skin;
      if ((p.position[j] - p.position[i]).squaredNorm() < reach * reach) pairs.insert({i, j});
    }
  return pairs;
}

void expect_same_pairs_as_brute_force(double ratio, int threads) {
  ParticleStore particles = random_cloud(0.002, ratio, 7);
  const double skin = 0.1 * 0.002;
  NeighbourSearch search(skin);
  search.rebuild(particles, threads);  // re-sorts the slots: compare after it
  const PairList& list = search.pairs();
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  std::size_t entries = 0;
  for (std::uint32_t i = 0; i + 1 < list.row_start.size(); ++i)
    for (std::uint32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      EXPECT_LT(i, list.partner[k]);
      listed.insert({i, list.partner[k]});
      ++entries;
    }
  EXPECT_EQ(entries, listed.size()) << "a pair listed twice";
  const auto expected = brute_force(particles, skin);
  EXPECT_EQ(listed, expected) << particles.size() << " particles, size ratio " << ratio;
  EXPECT_GT(expected.size(), particles.size());  // a dense cloud: the test has pairs to find
}

TEST(NeighbourSearchWide, NarrowGradingFindsExactlyTheBruteForcePairs) { expect_same_pairs_as_brute_force(1.5, 1); }
TEST(NeighbourSearchWide, FiveToOneFindsExactlyTheBruteForcePairs) { expect_same_pairs_as_brute_force(5.0, 2); }
TEST(NeighbourSearchWide, TenToOneFindsExactlyTheBruteForcePairs) { expect_same_pairs_as_brute_force(10.0, 2); }

}  // namespace
}  // namespace fdcosim::dem
