// The tiled exact scan returns exactly what a naive one-query-at-a-time scan returns, for every kernel and for
// sizes that are not multiples of the tile; hnsw agrees with it on almost all queries.
#include <gtest/gtest.h>

#include <random>

#include "search/exact_index.hpp"
#include "search/hnsw_index.hpp"

namespace rangesift::search {
namespace {

// SIFT-like data: clusters of perturbed centres, so neighbours are meaningful and ties occur.
std::vector<std::uint8_t> clustered(std::size_t n, std::size_t clusters, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> centres(clusters * 128);
  for (auto& c : centres) c = static_cast<std::uint8_t>(rng() % 120);
  std::normal_distribution<float> noise(0.f, 6.f);
  std::vector<std::uint8_t> out(n * 128);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = rng() % clusters;
    for (std::size_t k = 0; k < 128; ++k)
      out[i * 128 + k] = static_cast<std::uint8_t>(std::clamp(float(centres[c * 128 + k]) + noise(rng), 0.f, 255.f));
  }
  return out;
}

void expect_same(const std::vector<Neighbour>& got, const std::vector<Neighbour>& want, const char* what) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].index, want[i].index) << what << " query " << i;
    EXPECT_EQ(got[i].dist2, want[i].dist2) << what << " query " << i;
    EXPECT_EQ(got[i].second_dist2, want[i].second_dist2) << what << " query " << i;
  }
}

class ExactSizes : public ::testing::TestWithParam<std::pair<std::size_t, std::size_t>> {};

TEST_P(ExactSizes, EqualsNaiveForEveryKernel) {
  const auto [n, nq] = GetParam();
  const auto rows = clustered(n, 40, 11);
  auto queries = clustered(nq, 40, 12);
  if (n > 0 && nq > 2) std::copy_n(rows.begin(), 128, queries.begin());  // an exact duplicate: distance 0
  std::vector<Neighbour> want(nq);
  naive_search(rows.data(), n, queries.data(), nq, want.data());
  for (kernel::Isa isa : kernel::available_isas()) {
    ExactIndex index(rows.data(), n, kernel::kernel_for(isa));
    std::vector<Neighbour> got(nq);
    index.search(queries.data(), nq, got.data());
    expect_same(got, want, kernel::to_string(isa).data());
    index.search(queries.data(), nq, got.data());  // warmed-up second call: same answer
    expect_same(got, want, "repeat");
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, ExactSizes,
                         ::testing::Values(std::pair<std::size_t, std::size_t>{1, 3}, std::pair{2, 9},
                                           std::pair{31, 8}, std::pair{33, 17}, std::pair{2100, 45},
                                           std::pair{5000, 501}));

TEST(ExactIndex, TiesGoToTheLowestRowLikeASequentialScan) {
  std::vector<std::uint8_t> rows(70 * 128, 10);  // 70 identical rows
  std::vector<std::uint8_t> q(128, 12);
  for (kernel::Isa isa : kernel::available_isas()) {
    ExactIndex index(rows.data(), 70, kernel::kernel_for(isa));
    Neighbour nb;
    index.search(q.data(), 1, &nb);
    EXPECT_EQ(nb.index, 0) << kernel::to_string(isa);
    EXPECT_EQ(nb.dist2, 128u * 4u);
    EXPECT_EQ(nb.second_dist2, 128u * 4u);
  }
}

TEST(ExactIndex, EmptyDatabaseGivesNoNeighbour) {
  ExactIndex index(nullptr, 0);
  std::vector<std::uint8_t> q(128, 1);
  Neighbour nb;
  index.search(q.data(), 1, &nb);
  EXPECT_EQ(nb.index, -1);
}

TEST(HnswIndex, AgreesWithExactOnAlmostAllQueries) {
  // Queries near database rows (like a real match), not in the middle of a cluster where all rows are equidistant.
  const std::size_t n = 5000;
  const auto rows = clustered(n, 100, 21);
  std::mt19937 rng(22);
  std::vector<std::uint8_t> queries(300 * 128);
  for (std::size_t i = 0; i < 300; ++i) {
    const std::size_t r = rng() % n;
    for (std::size_t k = 0; k < 128; ++k)
      queries[i * 128 + k] = static_cast<std::uint8_t>(std::clamp(int{rows[r * 128 + k]} + int(rng() % 7) - 3, 0, 255));
  }
  std::vector<Neighbour> exact(300), approx(300);
  naive_search(rows.data(), n, queries.data(), 300, exact.data());
  auto index = HnswIndex::build(rows.data(), n, HnswParams{.ef_search = 64});
  ASSERT_TRUE(index) << index.error().message();
  (*index)->search(queries.data(), 300, approx.data());
  int same = 0;
  for (std::size_t i = 0; i < 300; ++i) {
    same += approx[i].index == exact[i].index;
    EXPECT_GE(approx[i].dist2, exact[i].dist2);  // never nearer than the true nearest
  }
  EXPECT_GE(same, 270) << "recall@1 " << same / 300.0;
  EXPECT_GT((*index)->memory_bytes(), n * 128u);
}

}  // namespace
}  // namespace rangesift::search
