// Voting, cutoff, ratio test, margin and option validation on a synthetic database.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "db/builder.hpp"
#include "search/searcher.hpp"

namespace rangesift::search {
namespace {

struct Fixture {
  std::string path;
  db::Database db;
};

std::vector<std::uint8_t> random_rows(std::size_t n, std::mt19937& rng) {
  std::vector<std::uint8_t> v(n * 128);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng() % 100);
  return v;
}

// Three objects of 200 random descriptors each.
Fixture make_db() {
  std::mt19937 rng(42);
  db::DatabaseBuilder b(db::OctaveMode::multi, 0.f);
  for (const char* name : {"ace", "boat", "graf"}) {
    db::NewObject o;
    o.name = name;
    o.width = 500;
    o.height = 500;
    o.descriptors = random_rows(200, rng);
    for (int i = 0; i < 200; ++i) o.keypoints.push_back({float(i % 20) * 25, float(i / 20) * 50, 2, 0});
    EXPECT_TRUE(b.add(std::move(o)));
  }
  Fixture f;
  f.path = (std::filesystem::temp_directory_path() / ("searcher_test_" + std::to_string(::getpid()) + ".rsdb")).string();
  EXPECT_TRUE(b.write(f.path));
  auto db = db::Database::open(f.path);
  EXPECT_TRUE(db) << db.error().message();
  f.db = std::move(*db);
  std::filesystem::remove(f.path);  // the mapping stays valid
  return f;
}

// Query: `count` descriptors of object `obj` with +-noise per byte, keypoints at the same places (identity geometry).
sift::Features query_of(const db::Database& db, std::size_t obj, std::size_t count, int noise, std::uint32_t seed) {
  std::mt19937 rng(seed);
  sift::Features f;
  const auto& o = db.object(obj);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t* d = db.descriptors() + (o.first_descriptor + i) * 128;
    for (std::size_t k = 0; k < 128; ++k)
      f.descriptors.push_back(static_cast<std::uint8_t>(std::clamp(int{d[k]} + int(rng() % (2 * noise + 1)) - noise, 0, 255)));
    const auto& kp = db.keypoints()[o.first_descriptor + i];
    f.keypoints.push_back({kp.x, kp.y, kp.sigma, kp.angle, 1.f, 0, 0});
  }
  return f;
}

TEST(Searcher, VotesForTheObjectTheDescriptorsComeFrom) {
  Fixture f = make_db();
  Searcher s(f.db, SearchOptions{});
  auto r = s.process(query_of(f.db, 1, 50, 3, 1));
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->object_id, 1);
  EXPECT_EQ(r->votes, 50u);
  EXPECT_EQ(r->runner_up_votes, 0u);
  EXPECT_EQ(r->descriptors, 50u);
  EXPECT_FLOAT_EQ(r->confidence, 1.f);
  EXPECT_EQ(s.votes()[1], 50u);
}

TEST(Searcher, CutoffStopsFarNeighboursFromVoting) {
  Fixture f = make_db();
  // Noise +-20 per byte: distance ~ sqrt(128 * 140) ~ 134 > 100.
  const auto q = query_of(f.db, 2, 40, 20, 2);
  Searcher s(f.db, SearchOptions{});
  auto r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, -1);
  EXPECT_LT(r->votes, 3u);
  ASSERT_TRUE(s.set_options(SearchOptions{.cutoff = 200.f}));
  r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, 2);
  EXPECT_EQ(r->votes, 40u);
}

TEST(Searcher, MinVotesAndMarginDecideNoObject) {
  Fixture f = make_db();
  Searcher s(f.db, SearchOptions{.min_votes = 3});
  auto two = query_of(f.db, 0, 2, 1, 3);
  auto r = s.process(two);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, -1);
  EXPECT_EQ(r->candidate_id, 0);
  EXPECT_EQ(r->votes, 2u);
  // 10 votes for ace, 9 for boat: margin 1.11 < 1.2.
  auto mixed = query_of(f.db, 0, 10, 1, 4);
  auto boat = query_of(f.db, 1, 9, 1, 5);
  mixed.descriptors.insert(mixed.descriptors.end(), boat.descriptors.begin(), boat.descriptors.end());
  mixed.keypoints.insert(mixed.keypoints.end(), boat.keypoints.begin(), boat.keypoints.end());
  r = s.process(mixed);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, -1);
  EXPECT_EQ(r->votes, 10u);
  EXPECT_EQ(r->runner_up_id, 1);
  EXPECT_EQ(r->runner_up_votes, 9u);
  ASSERT_TRUE(s.set_options(SearchOptions{.min_margin = 1.1f}));
  r = s.process(mixed);
  EXPECT_EQ(r->object_id, 0);
  EXPECT_NEAR(r->confidence, 0.1f, 1e-6);
}

TEST(Searcher, RatioTestDropsAmbiguousNeighbours) {
  Fixture f = make_db();
  // A query exactly between two database rows of different objects: nearest / second = 1.
  sift::Features q;
  const std::uint8_t* a = f.db.descriptors();
  const std::uint8_t* b = f.db.descriptors() + 200 * 128;
  for (int copy = 0; copy < 5; ++copy) {
    for (std::size_t k = 0; k < 128; ++k) q.descriptors.push_back(static_cast<std::uint8_t>((a[k] + b[k]) / 2));
    q.keypoints.push_back({});
  }
  Searcher s(f.db, SearchOptions{.cutoff = 1000.f, .ratio = 0.8f});
  auto r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->votes, 0u);
  ASSERT_TRUE(s.set_options(SearchOptions{.cutoff = 1000.f}));
  r = s.process(q);
  EXPECT_EQ(r->votes, 5u);
}

TEST(Searcher, GeometricVerificationCountsInliers) {
  Fixture f = make_db();
  Searcher s(f.db, SearchOptions{.verify_geometry = true, .min_inliers = 10});
  auto q = query_of(f.db, 2, 60, 2, 6);
  auto r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, 2);
  EXPECT_GE(r->inliers, 58u);
  // Same descriptors, scrambled positions: votes stay, geometry fails.
  std::mt19937 rng(7);
  for (auto& kp : q.keypoints) {
    kp.x = float(rng() % 500);
    kp.y = float(rng() % 500);
  }
  r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->votes, 60u);
  EXPECT_EQ(r->object_id, -1);
  EXPECT_LT(r->inliers, 10u);
}

TEST(Searcher, RejectsBadOptionsAndFeatures) {
  EXPECT_FALSE(validate(SearchOptions{.cutoff = 0.f}));
  EXPECT_FALSE(validate(SearchOptions{.min_votes = 0}));
  EXPECT_FALSE(validate(SearchOptions{.min_margin = 0.5f}));
  EXPECT_FALSE(validate(SearchOptions{.ratio = 1.5f}));
  EXPECT_FALSE(validate(SearchOptions{.verify_geometry = true, .min_inliers = 2}));
  auto e = validate(SearchOptions{.cutoff = -3.f});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message().find("cutoff = -3"), std::string::npos) << e.error().message();
  EXPECT_TRUE(validate(SearchOptions{}));

  Fixture f = make_db();
  Searcher bad(f.db, SearchOptions{.ratio = 2.f});
  EXPECT_FALSE(bad.process(sift::Features{}));
  Searcher s(f.db, SearchOptions{});
  EXPECT_FALSE(s.set_options(SearchOptions{.cutoff = std::nanf("")}));
  sift::Features broken;
  broken.keypoints.resize(2);
  broken.descriptors.resize(100);
  EXPECT_FALSE(s.process(broken));
  auto empty = s.process(sift::Features{});
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->object_id, -1);
}

}  // namespace
}  // namespace rangesift::search
