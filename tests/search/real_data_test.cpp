// Real descriptors (Oxford affine images, Stanford MVS Ace pair): the exact scan equals the naive reference, and
// the Searcher recognises real objects - the Ace DVD cover in clutter, boat and graf img2/img3 from img1.
#include <gtest/gtest.h>

#include <filesystem>

#include "db/builder.hpp"
#include "reference_features.hpp"
#include "search/exact_index.hpp"
#include "search/searcher.hpp"

namespace rangesift::search {
namespace {

const std::string kData = RANGESIFT_DATA_DIR;

sift::Features features_of(const std::string& rel) {
  const cv::Mat img = testing::load_gray(kData + "/" + rel);
  EXPECT_FALSE(img.empty()) << rel;
  return testing::opencv_sift(img);
}

TEST(RealDescriptors, ExactScanEqualsNaive) {
  const auto db = features_of("oxford_affine/boat/img1.png");
  auto q = features_of("oxford_affine/boat/img2.png");
  const std::size_t nq = std::min<std::size_t>(q.size(), 500);
  ASSERT_GT(db.size(), 1000u);
  std::vector<Neighbour> want(nq);
  naive_search(db.descriptors.data(), db.size(), q.descriptors.data(), nq, want.data());
  for (kernel::Isa isa : kernel::available_isas()) {
    ExactIndex index(db.descriptors.data(), db.size(), kernel::kernel_for(isa));
    std::vector<Neighbour> got(nq);
    index.search(q.descriptors.data(), nq, got.data());
    for (std::size_t i = 0; i < nq; ++i) {
      ASSERT_EQ(got[i].index, want[i].index) << kernel::to_string(isa) << " " << i;
      ASSERT_EQ(got[i].dist2, want[i].dist2);
      ASSERT_EQ(got[i].second_dist2, want[i].second_dist2);
    }
  }
}

class Recognition : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    db::DatabaseBuilder b(db::OctaveMode::multi, 0.f);
    auto add = [&](const std::string& name, const std::string& rel) {
      const cv::Mat img = testing::load_gray(kData + "/" + rel);
      ASSERT_FALSE(img.empty()) << rel;
      const auto f = testing::opencv_sift(img);
      db::NewObject o;
      o.name = name;
      o.image_path = rel;
      o.width = img.cols;
      o.height = img.rows;
      o.descriptors = f.descriptors;
      for (const auto& k : f.keypoints) o.keypoints.push_back({k.x, k.y, k.sigma, k.angle});
      ASSERT_TRUE(b.add(std::move(o)));
    };
    add("ace", "recognition_pairs/stanford_mvs_ace/Ace_0.png");
    for (const char* seq : {"bark", "bikes", "boat", "graf", "leuven", "trees", "ubc", "wall"})
      add(seq, std::string("oxford_affine/") + seq + "/img1.png");
    path_ = new std::string((std::filesystem::temp_directory_path() / ("recognition_" + std::to_string(::getpid()) + ".rsdb")).string());
    ASSERT_TRUE(b.write(*path_));
    auto db = db::Database::open(*path_);
    ASSERT_TRUE(db) << db.error().message();
    db_ = new db::Database(std::move(*db));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete db_;
    delete path_;
  }
  static std::string name_of(const search::Recognition& r) { return std::string(db_->object_name(r.object_id)); }

  static inline db::Database* db_ = nullptr;
  static inline std::string* path_ = nullptr;
};

TEST_F(Recognition, AceCoverInClutterIsRecognised) {
  const auto q = features_of("recognition_pairs/stanford_mvs_ace/Ace_1.png");
  // The thesis' cutoff 100 keeps ~40 % of true Ace matches (MANIFEST.md); it still wins by a wide margin.
  Searcher s(*db_, SearchOptions{});
  auto r = s.process(q);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(name_of(*r), "ace") << "votes " << r->votes << " runner-up " << db_->object_name(r->runner_up_id) << " "
                                << r->runner_up_votes;
  // With geometric verification the clutter's stray votes cannot carry it.
  ASSERT_TRUE(s.set_options(SearchOptions{.cutoff = 150.f, .verify_geometry = true, .min_inliers = 12}));
  r = s.process(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(name_of(*r), "ace");
  EXPECT_GE(r->inliers, 12u);
  std::printf("ace: votes %u runner-up %u inliers %u\n", r->votes, r->runner_up_votes, r->inliers);
}

TEST_F(Recognition, BoatAndGrafViewsAreRecognisedFromImg1) {
  Searcher s(*db_, SearchOptions{.cutoff = 150.f});
  for (const char* seq : {"boat", "graf"})
    for (const char* img : {"img2.png", "img3.png"}) {
      auto r = s.process(features_of(std::string("oxford_affine/") + seq + "/" + img));
      ASSERT_TRUE(r);
      EXPECT_EQ(name_of(*r), seq) << seq << "/" << img << ": votes " << r->votes << ", runner-up "
                                  << db_->object_name(r->runner_up_id) << " " << r->runner_up_votes;
    }
}

TEST_F(Recognition, AnUnrelatedImageIsNoObjectWithGeometry) {
  // bark img6 is bark at zoom 0.25 + rotation: not in the database as such; iguazu is not in it at all.
  Searcher s(*db_, SearchOptions{.cutoff = 150.f, .verify_geometry = true, .min_inliers = 12});
  auto r = s.process(features_of("oxford_affine/iguazu/img1.pgm"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->object_id, -1) << name_of(*r) << " votes " << r->votes << " inliers " << r->inliers;
}

}  // namespace
}  // namespace rangesift::search
