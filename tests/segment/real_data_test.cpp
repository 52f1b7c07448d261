// Segmentation on real RGB-D frames from ../shared/data (see each folder's INFO.md for units). The data has no object
// labels; where a test names an object's extent, it was read by eye from the depth image and is written down here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>

#include "segment/range_decode.hpp"
#include "segment/segmenter.hpp"

namespace rangesift::segment {
namespace {

const std::string kData = RANGESIFT_DATA_DIR;

struct Frame {
  cv::Mat colour;
  DecodedRange range;
};

Frame load(const std::string& colour, const std::string& range, const std::string& unit, bool byteswap = false) {
  Frame f;
  f.colour = cv::imread(kData + "/" + colour, cv::IMREAD_COLOR);
  const cv::Mat raw = cv::imread(kData + "/" + range, cv::IMREAD_UNCHANGED);
  if (f.colour.empty() || raw.empty()) return f;
  auto u = parse_range_unit(unit);
  EXPECT_TRUE(u);
  auto d = decode_range(raw, *u, byteswap);
  EXPECT_TRUE(d) << (d ? "" : d.error().what());
  if (d) f.range = *d;
  return f;
}

#define LOAD_OR_SKIP(f) \
  if ((f).colour.empty() || (f).range.range.empty()) GTEST_SKIP() << "data not present in " << kData

double overlap_1d(int a0, int a1, int b0, int b1) {
  const int inter = std::max(0, std::min(a1, b1) - std::max(a0, b0));
  const int uni = std::max(a1, b1) - std::min(a0, b0);
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

void expect_sane(std::span<const Segment> segs, const SegmenterOptions& o, cv::Size range, cv::Size colour) {
  for (const auto& s : segs) {
    EXPECT_LE(s.box_range.area(), o.max_area_fraction * range.area()) << "sid " << s.sid;
    EXPECT_GE(s.pixel_count, static_cast<std::uint32_t>(o.min_area_px));
    EXPECT_TRUE((s.box_colour & cv::Rect({0, 0}, colour)) == s.box_colour);
    EXPECT_GE(s.median_range_mm, o.min_range_mm);
    EXPECT_LT(s.median_range_mm, o.max_range_mm);
  }
}

// Ground suppression + light opening: the floor otherwise joins people's feet into one blob.
SegmenterOptions people_options() {
  SegmenterOptions o;
  o.ground_slope = 0.0015f;
  o.morph_open = 2;
  o.min_area_px = 400;
  return o;
}

TEST(RealData, PclFivePeopleOneSegmentPerPersonApartInRange) {
  auto f = load("pcl_organized_rgbd/converted/five_people_rgb.png",
                "pcl_organized_rgbd/converted/five_people_depth_mm.png", "mm");
  LOAD_OR_SKIP(f);
  const auto o = people_options();
  Segmenter seg(o, Calibration{});
  auto r = seg.process(f.colour.size(), RangeInput{f.range.range, f.range.unit_mm}, 1, 0, 0);
  ASSERT_TRUE(r) << r.error().what();
  expect_sane(*r, o, f.range.range.size(), f.colour.size());
  // The three people on the right stand apart in range (1.8, 2.6, 2.8 m); their x extents read from the depth image.
  struct Person {
    int x0, x1;
    float lo_mm, hi_mm;
  };
  const Person people[] = {{455, 610, 1700, 2100}, {365, 470, 2400, 2700}, {275, 370, 2650, 2950}};
  std::set<std::uint64_t> used;
  for (const auto& p : people) {
    const Segment* best = nullptr;
    double b = 0;
    for (const auto& s : *r) {
      const double v = overlap_1d(p.x0, p.x1, s.box_colour.x, s.box_colour.x + s.box_colour.width);
      if (v > b) {
        b = v;
        best = &s;
      }
    }
    ASSERT_NE(best, nullptr);
    EXPECT_GE(b, 0.8) << "person at x " << p.x0 << ".." << p.x1;
    EXPECT_GE(best->box_colour.height, 250) << "a whole person, not a part";
    EXPECT_GE(best->median_range_mm, p.lo_mm);
    EXPECT_LE(best->median_range_mm, p.hi_mm);
    EXPECT_TRUE(used.insert(best->sid).second) << "two people in one segment";
  }
  // Without ground suppression the nearest person merges with the floor into a background-sized blob and is lost.
  Segmenter plain(SegmenterOptions{}, Calibration{});
  auto r2 = plain.process(f.colour.size(), RangeInput{f.range.range}, 1, 0, 0);
  ASSERT_TRUE(r2);
  for (const auto& s : *r2) EXPECT_FALSE(overlap_1d(455, 610, s.box_colour.x, s.box_colour.br().x) >= 0.8);
}

TEST(RealData, PclLaptopAndBoxSeparateFromTable) {
  auto f = load("pcl_organized_rgbd/converted/frame_20121214T142255.814212_rgb.png",
                "pcl_organized_rgbd/converted/frame_20121214T142255.814212_depth_mm.png", "mm");
  LOAD_OR_SKIP(f);
  // A near scene: 100 mm bins over 0.6-1.8 m.
  SegmenterOptions o = people_options();
  o.bins = 12;
  o.min_range_mm = 600;
  o.max_range_mm = 1800;
  o.ground_slope = 0.001f;
  o.merge_gap_mm = 50;
  Segmenter seg(o, Calibration{});
  auto r = seg.process(f.colour.size(), RangeInput{f.range.range}, 1, 0, 0);
  ASSERT_TRUE(r) << r.error().what();
  expect_sane(*r, o, f.range.range.size(), f.colour.size());
  const cv::Rect laptop(130, 145, 245, 175), box(375, 180, 130, 135);  // read from the depth image
  auto iou = [](cv::Rect a, cv::Rect b) { return static_cast<double>((a & b).area()) / (a | b).area(); };
  const Segment* lap = nullptr;
  const Segment* bx = nullptr;
  for (const auto& s : *r) {
    if (!lap || iou(s.box_colour, laptop) > iou(lap->box_colour, laptop)) lap = &s;
    const cv::Point c = (s.box_colour.tl() + s.box_colour.br()) / 2;
    if (box.contains(c) && (!bx || s.pixel_count > bx->pixel_count)) bx = &s;
  }
  ASSERT_NE(lap, nullptr);
  EXPECT_GE(iou(lap->box_colour, laptop), 0.8);
  ASSERT_NE(bx, nullptr) << "no segment on the box";
  EXPECT_NE(bx->sid, lap->sid);
  EXPECT_EQ((bx->box_colour & lap->box_colour).area(), 0) << "laptop and box must not share a segment";
  EXPECT_LT(lap->box_colour.area(), f.colour.size().area() / 4) << "the laptop must not include the table";
}

struct Case {
  const char* name;
  const char* colour;
  const char* range;
  const char* unit;
  bool byteswap;
};

class RealFrames : public ::testing::TestWithParam<Case> {};

TEST_P(RealFrames, SegmentsProducedNoneTooLarge) {
  const Case& c = GetParam();
  auto f = load(c.colour, c.range, c.unit, c.byteswap);
  LOAD_OR_SKIP(f);
  const SegmenterOptions o;
  Segmenter seg(o, Calibration{});
  auto r = seg.process(f.colour.size(), RangeInput{f.range.range, f.range.unit_mm}, 1, 0, 0);
  ASSERT_TRUE(r) << r.error().what();
  EXPECT_GE(r->size(), 2u) << c.name;
  expect_sane(*r, o, f.range.range.size(), f.colour.size());
}

INSTANTIATE_TEST_SUITE_P(Frames, RealFrames,
                         ::testing::Values(Case{"office1", "pcl_organized_rgbd/converted/office1_rgb.png",
                                                "pcl_organized_rgbd/converted/office1_depth_mm.png", "mm", false},
                                           Case{"tum", "open3d_rgbd/RGBD/other_formats/TUM_color.png",
                                                "open3d_rgbd/RGBD/other_formats/TUM_depth.png", "counts:0.2", false},
                                           Case{"redwood", "open3d_rgbd/RGBD/color/00000.jpg",
                                                "open3d_rgbd/RGBD/depth/00000.png", "mm", false},
                                           Case{"rtabmap17", "rtabmap_rgbd/rgbd/rgb/17.jpg",
                                                "rtabmap_rgbd/rgbd/depth/17.png", "mm", false},
                                           Case{"rtabmap154", "rtabmap_rgbd/rgbd/rgb/154.jpg",
                                                "rtabmap_rgbd/rgbd/depth/154.png", "mm", false}),
                         [](const ::testing::TestParamInfo<Case>& tp) { return std::string(tp.param.name); });

// SUN RGB-D stores mm with the bits rotated; NYU stores byte-swapped raw Kinect disparity (INFO.md).
TEST(RealData, SunAndNyuAfterTheirDecoding) {
  const cv::Mat sun_raw = cv::imread(kData + "/open3d_rgbd/RGBD/other_formats/SUN_depth.png", cv::IMREAD_UNCHANGED);
  const cv::Mat sun_rgb = cv::imread(kData + "/open3d_rgbd/RGBD/other_formats/SUN_color.jpg", cv::IMREAD_COLOR);
  const cv::Mat nyu_raw = cv::imread(kData + "/open3d_rgbd/RGBD/other_formats/NYU_depth.pgm", cv::IMREAD_UNCHANGED);
  const cv::Mat nyu_rgb = cv::imread(kData + "/open3d_rgbd/RGBD/other_formats/NYU_color.ppm", cv::IMREAD_COLOR);
  if (sun_raw.empty() || nyu_raw.empty() || sun_rgb.empty() || nyu_rgb.empty()) GTEST_SKIP() << "data not present";
  ASSERT_EQ(sun_raw.type(), CV_16UC1);
  cv::Mat sun_mm(sun_raw.size(), CV_16UC1);
  for (int y = 0; y < sun_raw.rows; ++y)
    for (int x = 0; x < sun_raw.cols; ++x) {
      const std::uint16_t d = sun_raw.at<std::uint16_t>(y, x);
      sun_mm.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>((d >> 3) | (d << 13));
    }
  ASSERT_EQ(nyu_raw.type(), CV_16UC1);
  cv::Mat nyu_m(nyu_raw.size(), CV_32FC1);
  for (int y = 0; y < nyu_raw.rows; ++y)
    for (int x = 0; x < nyu_raw.cols; ++x) {
      const std::uint16_t v = nyu_raw.at<std::uint16_t>(y, x);
      const int raw = (v >> 8) | ((v & 0xff) << 8);
      nyu_m.at<float>(y, x) = raw >= 2047 ? 0.f : 351.3f / (1092.5f - static_cast<float>(raw));
    }
  const SegmenterOptions o;
  for (const auto& [rgb, range] : {std::pair{sun_rgb, sun_mm}, std::pair{nyu_rgb, nyu_m}}) {
    Segmenter seg(o, Calibration{});
    auto r = seg.process(rgb.size(), RangeInput{range}, 1, 0, 0);
    ASSERT_TRUE(r) << r.error().what();
    EXPECT_GE(r->size(), 1u);
    expect_sane(*r, o, range.size(), rgb.size());
  }
}

// Middlebury: ground-truth disparity turned into inverse depth (range = K / value); bins then cut disparity layers.
TEST(RealData, MiddleburyDisparityLayersAreSeparateSegments) {
  for (const char* scene : {"cones", "teddy"}) {
    auto f = load(std::string("middlebury_2001_2003/") + scene + "/im2.png",
                  std::string("middlebury_2001_2003/") + scene + "/disp2.png", "disparity:400000");
    LOAD_OR_SKIP(f);
    const SegmenterOptions o;
    Segmenter seg(o, Calibration{});
    auto r = seg.process(f.colour.size(), RangeInput{f.range.range}, 1, 0, 0);
    ASSERT_TRUE(r) << r.error().what();
    expect_sane(*r, o, f.range.range.size(), f.colour.size());
    std::set<int> layers;
    for (const auto& s : *r) {
      if (s.pixel_count >= 1000) layers.insert(s.bin);
    }
    EXPECT_GE(layers.size(), 3u) << scene << ": large segments in only " << layers.size() << " range layers";
  }
}

}  // namespace
}  // namespace rangesift::segment
