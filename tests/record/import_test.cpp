// Import of the real RGB-D set pcl_organized_rgbd, read back pixel for pixel, and export -> import round trip.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "record/image_files.hpp"
#include "record/reader.hpp"
#include "record_test_util.hpp"

namespace rangesift::record {
namespace {

const std::string kPcl = std::string(RANGESIFT_DATA_DIR) + "/pcl_organized_rgbd/converted";

TEST(Import, PclOrganizedRgbdReadsBackPixelForPixel) {
  if (!std::filesystem::exists(kPcl)) GTEST_SKIP() << kPcl << " not present";
  const auto path = testing::temp_path("pcl.rsrec");
  auto r = import_pngs(kPcl, path, {});
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->pairs, 3u);
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader);
  const auto& h = (*reader)->header();
  ASSERT_EQ(h.streams.size(), 2u);
  EXPECT_NEAR(h.streams[0].intrinsics.fx, 525.0, 0.01);
  EXPECT_EQ(h.streams[1].format, PixelFormat::range_u16);
  // Files are imported in name order: five_people, frame_..., office1.
  const cv::Mat depth = cv::imread(kPcl + "/five_people_depth_mm.png", cv::IMREAD_UNCHANGED);
  const cv::Mat rgb = cv::imread(kPcl + "/five_people_rgb.png", cv::IMREAD_COLOR);
  FrameView f;
  ASSERT_EQ((*reader)->next(f), ParseStatus::ok);
  ASSERT_EQ(f.image.size(), rgb.total() * 3);
  EXPECT_EQ(std::memcmp(f.image.data(), rgb.data, f.image.size()), 0);
  ASSERT_EQ((*reader)->next(f), ParseStatus::ok);
  EXPECT_EQ(f.meta.format, PixelFormat::range_u16);
  ASSERT_EQ(f.image.size(), depth.total() * 2);
  EXPECT_EQ(std::memcmp(f.image.data(), depth.data, f.image.size()), 0);
  // Real depth: a person at ~1.8-8 m, zeros where there is no return. A record's pixels need not be 2-byte aligned
  // in the file (its header's length varies), so the values are copied out, not read through a cast.
  std::vector<std::uint16_t> mm(depth.total());
  std::memcpy(mm.data(), f.image.data(), mm.size() * sizeof(std::uint16_t));
  int valid = 0;
  for (const std::uint16_t v : mm) valid += v > 0 ? 1 : 0;
  EXPECT_GT(valid, static_cast<int>(depth.total() / 2));
  const auto report = (*reader)->scan();
  EXPECT_EQ(report.status, ParseStatus::end);
  EXPECT_EQ(report.good_records, 6u);

  // Export and import again: same pixels.
  const auto dir = testing::temp_path("pcl_export");
  auto e = export_pngs(path, dir);
  ASSERT_TRUE(e) << e.error().message();
  EXPECT_EQ(e->pairs, 3u);
  const auto again = testing::temp_path("pcl_again.rsrec");
  ASSERT_TRUE(import_pngs(dir, again, {}));
  auto r1 = Reader::open(path);
  auto r2 = Reader::open(again);
  ASSERT_TRUE(r1 && r2);
  FrameView a, b;
  int n = 0;
  while ((*r1)->next(a) == ParseStatus::ok) {
    ASSERT_EQ((*r2)->next(b), ParseStatus::ok);
    ASSERT_EQ(a.image.size(), b.image.size());
    EXPECT_EQ(std::memcmp(a.image.data(), b.image.data(), a.image.size()), 0) << "record " << n;
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(Import, ErrorsNameTheFolder) {
  const auto path = testing::temp_path("none.rsrec");
  auto r = import_pngs("/nonexistent/dir", path, {});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("/nonexistent/dir"), std::string::npos);
  const auto empty = testing::temp_path("empty_dir");
  std::filesystem::create_directories(empty);
  auto r2 = import_pngs(empty, path, {});
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().what().find("no image pairs"), std::string::npos);
}

}  // namespace
}  // namespace rangesift::record
