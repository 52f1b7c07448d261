// Segmenter on synthetic ToF scenes with known boxes (thesis 9.x setup: planar posters at 2-5 m before a wall at 7 m),
// bin-border merging, background rejection, projection modes and bad input.
#include "segment/segmenter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include <opencv2/core.hpp>

#include "segment/rescaler.hpp"
#include "segment/synthetic_scene.hpp"

namespace rangesift::segment {
namespace {

using synthetic::iou;
using synthetic::make_scene;
using synthetic::Object;

cv::Rect2d as2d(const cv::Rect& r) { return {double(r.x), double(r.y), double(r.width), double(r.height)}; }

Result<std::span<const Segment>> run(Segmenter& s, const synthetic::Scene& scene, std::uint64_t frame = 1) {
  return s.process(scene.colour.size(), RangeInput{scene.range_mm}, frame, 100, 90);
}

// The segment whose colour box overlaps `truth` most.
const Segment* best_match(std::span<const Segment> segs, const cv::Rect2d& truth, double* best_iou = nullptr) {
  const Segment* best = nullptr;
  double b = 0;
  for (const auto& s : segs) {
    const double v = iou(as2d(s.box_colour), truth);
    if (v > b) {
      b = v;
      best = &s;
    }
  }
  if (best_iou) *best_iou = b;
  return best;
}

class Posters : public ::testing::TestWithParam<float> {};

TEST_P(Posters, BoxMedianAndScaleMatchTruth) {
  const float d = GetParam();
  synthetic::Options o;
  o.seed = static_cast<std::uint32_t>(d);
  o.objects = {Object{.distance_mm = d, .width_mm = 1000, .height_mm = 800, .centre_x_mm = 150, .centre_y_mm = -100}};
  const auto scene = make_scene(o);
  Segmenter seg(SegmenterOptions{}, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r) << r.error().what();
  ASSERT_EQ(r->size(), 1u) << "the wall must not become a segment; got " << r->size();
  const Segment& s = (*r)[0];
  EXPECT_GE(iou(as2d(s.box_colour), scene.truth_colour[0]), 0.9);
  EXPECT_GE(iou(as2d(s.box_range), scene.truth_range[0]), 0.9);
  EXPECT_NEAR(s.median_range_mm, d, 0.01 * d);
  EXPECT_EQ(s.bin, static_cast<int>(d / (8000.f / 9)));

  // Rescale against a reference beyond every poster so each is a down-scale: truth factor d / 6000.
  Rescaler rescaler(RescaleOptions{.reference_distance_mm = 6000});
  cv::Mat buffer;
  auto out = rescaler.process(scene.colour, s, buffer);
  ASSERT_TRUE(out) << out.error().what();
  const double truth_scale = d / 6000.0;
  EXPECT_NEAR(out->scale, truth_scale, 0.02 * truth_scale);
  EXPECT_NEAR(out->distance_mm, d, 0.01 * d);
  // The rescaled image is as large as the true object box shrunk by the true factor.
  EXPECT_NEAR(out->image.cols, scene.truth_colour[0].width * truth_scale, 0.05 * scene.truth_colour[0].width * truth_scale);
  EXPECT_EQ(out->image.type(), CV_8UC1);
}

INSTANTIATE_TEST_SUITE_P(Synthetic, Posters, ::testing::Values(2000.f, 3000.f, 4000.f, 5000.f));

TEST(Segmenter, FourPostersInOneSceneEachSeparate) {
  synthetic::Options o;
  o.seed = 42;
  // Laid out inside the field of view (+-0.4 d at distance d), not overlapping.
  o.objects = {Object{2000, 400, 500, -550, 0}, Object{3000, 400, 600, -250, 0}, Object{4000, 500, 700, 450, 0},
               Object{5000, 800, 900, 1450, 0}};
  const auto scene = make_scene(o);
  Segmenter seg(SegmenterOptions{}, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r) << r.error().what();
  EXPECT_EQ(r->size(), 4u);
  std::set<const Segment*> used;
  for (std::size_t i = 0; i < 4; ++i) {
    double v = 0;
    const Segment* m = best_match(*r, scene.truth_colour[i], &v);
    ASSERT_NE(m, nullptr);
    EXPECT_GE(v, 0.9) << "poster at " << o.objects[i].distance_mm;
    EXPECT_NEAR(m->median_range_mm, o.objects[i].distance_mm, 0.01 * o.objects[i].distance_mm);
    EXPECT_TRUE(used.insert(m).second);
  }
  // Running SIDs, nearest first, timestamps carried.
  for (std::size_t i = 0; i < r->size(); ++i) {
    EXPECT_EQ((*r)[i].sid, i + 1);
    EXPECT_EQ((*r)[i].t_colour_ns, 100);
    EXPECT_EQ((*r)[i].t_range_ns, 90);
    if (i > 0) {
      EXPECT_LE((*r)[i - 1].median_range_mm, (*r)[i].median_range_mm);
    }
  }
  auto r2 = run(seg, scene, 2);
  ASSERT_TRUE(r2);
  ASSERT_FALSE(r2->empty());
  EXPECT_EQ(r2->front().sid, 5u);
  EXPECT_EQ(r2->front().frame_id, 2u);
}

// A plate exactly on a bin border: noise scatters its pixels over two bins.
TEST(Segmenter, ObjectOnBinBorderIsOneSegment) {
  const float border = 3 * 8000.f / 9;  // 2666.7 mm
  synthetic::Options o;
  o.seed = 3;
  o.objects = {Object{.distance_mm = border + 5, .width_mm = 900, .height_mm = 900}};
  const auto scene = make_scene(o);
  Segmenter seg(SegmenterOptions{}, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r) << r.error().what();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_GE(iou(as2d((*r)[0].box_colour), scene.truth_colour[0]), 0.9);
  EXPECT_NEAR((*r)[0].median_range_mm, border + 5, 0.01 * border);
  EXPECT_EQ((*r)[0].bins_mask, (1u << 2) | (1u << 3));
  EXPECT_GT(seg.stats().merged, 0u);

  // Without merging the same scene falls apart: proves the check above can fail.
  SegmenterOptions no_merge;
  no_merge.merge_gap_mm = 0;
  Segmenter split(no_merge, Calibration{});
  auto r2 = run(split, scene);
  ASSERT_TRUE(r2);
  EXPECT_GE(r2->size(), 2u);
}

TEST(Segmenter, TiltedPlateAcrossBorderIsOneSegment) {
  synthetic::Options o;
  o.seed = 4;
  // 1000 mm wide, z from about 2610 to 2730 mm: the left part in bin 2, the right in bin 3.
  o.objects = {Object{.distance_mm = 2670, .width_mm = 1000, .height_mm = 700, .tilt_x = 0.12f}};
  o.noise_sigma_mm = 5;
  const auto scene = make_scene(o);
  Segmenter seg(SegmenterOptions{}, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 1u);
  EXPECT_GE(iou(as2d((*r)[0].box_colour), scene.truth_colour[0]), 0.9);
}

TEST(Segmenter, OverlappingObjectsFarApartInRangeStaySeparate) {
  synthetic::Options o;
  o.seed = 5;
  // A person-sized object at 2.4 m partly in front of a board at 3.1 m (adjacent bins, boxes overlap, 700 mm apart).
  o.objects = {Object{2400, 500, 1200, -200, 0}, Object{3100, 1400, 900, 300, 0}};
  const auto scene = make_scene(o);
  Segmenter seg(SegmenterOptions{}, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 2u);
  EXPECT_NEAR((*r)[0].median_range_mm, 2400, 24);
  EXPECT_NEAR((*r)[1].median_range_mm, 3100, 31);
  EXPECT_EQ(seg.stats().merged, 0u);
}

TEST(Segmenter, BackgroundRules) {
  synthetic::Options o;
  o.seed = 6;
  o.objects = {Object{3000, 800, 800, 0, 0}};
  const auto scene = make_scene(o);
  SegmenterOptions all_area;
  all_area.max_area_fraction = 1.0f;
  Segmenter keeps_wall(all_area, Calibration{});
  auto r = run(keeps_wall, scene);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->size(), 2u);  // poster + wall when nothing rejects the wall
  all_area.ignore_beyond_mm = 6500;
  Segmenter ignores(all_area, Calibration{});
  r = run(ignores, scene);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->size(), 1u);
  SegmenterOptions defaults;
  Segmenter by_area(defaults, Calibration{});
  r = run(by_area, scene);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->size(), 1u);
  EXPECT_GE(by_area.stats().rejected_background, 1u);
}

TEST(Segmenter, FloatMetresAndScaledUnitsGiveTheSameSegments) {
  synthetic::Options o;
  o.seed = 7;
  o.dropout_fraction = 0.05f;
  o.saturated_fraction = 0;
  o.objects = {Object{2500, 600, 600, -400, 0}, Object{4200, 900, 700, 600, 0}};
  const auto scene = make_scene(o);
  Segmenter a(SegmenterOptions{}, Calibration{});
  auto ra = run(a, scene);
  ASSERT_TRUE(ra);
  std::vector<Segment> expect(ra->begin(), ra->end());
  ASSERT_EQ(expect.size(), 2u);

  cv::Mat metres;
  scene.range_mm.convertTo(metres, CV_32FC1, 1e-3);
  metres.setTo(std::numeric_limits<float>::quiet_NaN(), scene.range_mm == 0);  // NaN = no return, as PCL clouds do
  Segmenter b(SegmenterOptions{}, Calibration{});
  auto rb = b.process(scene.colour.size(), RangeInput{metres}, 1, 0, 0);
  ASSERT_TRUE(rb);
  ASSERT_EQ(rb->size(), 2u);
  cv::Mat fifth_mm;  // TUM-style 5000 counts per metre
  scene.range_mm.convertTo(fifth_mm, CV_16UC1, 5.0);
  fifth_mm.setTo(0xffff, scene.range_mm > 13000);  // would overflow: mark as no return
  Segmenter c(SegmenterOptions{}, Calibration{});
  auto rc = c.process(scene.colour.size(), RangeInput{fifth_mm, 0.2f}, 1, 0, 0);
  ASSERT_TRUE(rc);
  ASSERT_EQ(rc->size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ((*rb)[i].box_range, expect[i].box_range);
    EXPECT_NEAR((*rb)[i].median_range_mm, expect[i].median_range_mm, 1.0);
    EXPECT_EQ((*rc)[i].box_range, expect[i].box_range);
    EXPECT_NEAR((*rc)[i].median_range_mm, expect[i].median_range_mm, 1.0);
  }
}

TEST(Segmenter, MorphologyRemovesSpeckleButKeepsObject) {
  synthetic::Options o;
  o.seed = 8;
  o.objects = {Object{3000, 900, 800, 0, 0}};
  auto scene = make_scene(o);
  // Speckle: isolated false returns at 1 m (ToF multipath / flying pixels).
  cv::RNG rng(8);
  for (int i = 0; i < 300; ++i) scene.range_mm.at<std::uint16_t>(rng.uniform(0, 144), rng.uniform(0, 176)) = 1000;
  SegmenterOptions opt;
  opt.min_area_px = 2;  // so speckle would come through without morphology
  Segmenter raw(opt, Calibration{});
  auto r = run(raw, scene);
  ASSERT_TRUE(r);
  const auto with_speckle = r->size();
  opt.morph_open = 1;
  opt.morph_close = 1;
  Segmenter cleaned(opt, Calibration{});
  r = run(cleaned, scene);
  ASSERT_TRUE(r);
  EXPECT_LT(r->size(), with_speckle);
  double v = 0;
  ASSERT_NE(best_match(*r, scene.truth_colour[0], &v), nullptr);
  EXPECT_GE(v, 0.9);
}

TEST(Segmenter, MaxSegmentsKeepsTheLargest) {
  synthetic::Options o;
  o.seed = 9;
  for (int i = 0; i < 6; ++i) o.objects.push_back(Object{3000, 150.f + 30 * i, 400, -1000.f + 400 * i, 0});
  const auto scene = make_scene(o);
  SegmenterOptions opt;
  opt.max_segments = 3;
  Segmenter seg(opt, Calibration{});
  auto r = run(seg, scene);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ(seg.stats().rejected_overflow, 3u);
  for (const auto& s : *r) EXPECT_GT(s.box_range.x, 176 / 2 - 10);  // the three widest are on the right
}

TEST(Segmenter, LinearCalibrationAndOutsideBoxes) {
  synthetic::Options o;
  o.seed = 10;
  o.objects = {Object{3000, 900, 800, 0, 0}};
  const auto scene = make_scene(o);
  const double sx = 1296.0 / 176, sy = 964.0 / 144;
  auto lin = make_linear(sx, sy, 20, -10);
  ASSERT_TRUE(lin);
  Segmenter seg(SegmenterOptions{}, *lin);
  auto r = run(seg, scene);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 1u);
  const auto& s = (*r)[0];
  EXPECT_NEAR(s.box_colour.x, s.box_range.x * sx + 20, 1.0);
  EXPECT_NEAR(s.box_colour.y, s.box_range.y * sy - 10, 1.0);

  auto away = make_linear(sx, sy, 5000, 0);  // everything lands right of the colour image
  ASSERT_TRUE(away);
  Segmenter out(SegmenterOptions{}, *away);
  r = run(out, scene);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->empty());
  EXPECT_EQ(out.stats().rejected_outside, 1u);

  auto partly = make_linear(sx, sy, 500, 0);  // partly outside: clipped to the image
  ASSERT_TRUE(partly);
  Segmenter clip(SegmenterOptions{}, *partly);
  r = run(clip, scene);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 1u);
  EXPECT_LE((*r)[0].box_colour.x + (*r)[0].box_colour.width, 1296);
}

TEST(Segmenter, PinholeProjectionHandlesParallax) {
  // Two 640x480 cameras with the same intrinsics; the colour camera is 50 mm to the right of the range camera, so a
  // point's colour x is fx * (X - 50) / Z + cx: near objects shift more than far ones.
  const PinholeIntrinsics k{525, 525, 319.5, 239.5, 640, 480};
  synthetic::Options o;
  o.range_size = o.colour_size = {640, 480};
  o.range_fx = 525;
  o.seed = 11;
  o.objects = {Object{1500, 400, 400, -300, 0}, Object{4000, 800, 800, 600, 0}};
  const auto scene = make_scene(o);
  auto same = make_pinhole(k, k, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0});
  auto shifted = make_pinhole(k, k, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-50, 0, 0});
  ASSERT_TRUE(same && shifted);
  Segmenter a(SegmenterOptions{}, *same);
  Segmenter b(SegmenterOptions{}, *shifted);
  Segmenter colocated(SegmenterOptions{}, Calibration{});
  auto ra = run(a, scene);
  auto rb = run(b, scene);
  auto rc = run(colocated, scene);
  ASSERT_TRUE(ra && rb && rc);
  ASSERT_EQ(ra->size(), 2u);
  ASSERT_EQ(rb->size(), 2u);
  ASSERT_EQ(rc->size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    // Identity extrinsics and equal intrinsics: the colour box is the range box (+-1 px from pixel-centre rounding).
    EXPECT_NEAR((*ra)[i].box_colour.x, (*ra)[i].box_range.x, 1);
    EXPECT_NEAR((*ra)[i].box_colour.width, (*ra)[i].box_range.width, 2);
    EXPECT_NEAR((*rc)[i].box_colour.x, (*rc)[i].box_range.x, 0);
  }
  const double near_shift = (*rb)[0].box_colour.x - (*ra)[0].box_colour.x;
  const double far_shift = (*rb)[1].box_colour.x - (*ra)[1].box_colour.x;
  EXPECT_NEAR(near_shift, -525.0 * 50 / 1500, 2.0);
  EXPECT_NEAR(far_shift, -525.0 * 50 / 4000, 2.0);
  // Radial range (ToF): off-axis values are larger than z; using z_depth on them would put points too far.
  auto radial = make_pinhole(k, k, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-50, 0, 0}, RangeKind::radial);
  ASSERT_TRUE(radial);
  Segmenter c(SegmenterOptions{}, *radial);
  auto rr = run(c, scene);
  ASSERT_TRUE(rr);
  EXPECT_EQ(rr->size(), 2u);
}

TEST(Segmenter, BadInputIsAnErrorOrEmptyNeverACrash) {
  Segmenter seg(SegmenterOptions{}, Calibration{});
  const cv::Mat empty;
  auto r = seg.process({640, 480}, RangeInput{empty}, 1, 0, 0);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("empty"), std::string::npos);

  const cv::Mat bytes(144, 176, CV_8UC1, cv::Scalar(10));
  r = seg.process({640, 480}, RangeInput{bytes}, 1, 0, 0);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("CV_8UC1"), std::string::npos) << r.error().what();

  const cv::Mat zeros(144, 176, CV_16UC1, cv::Scalar(0));
  r = seg.process({0, 480}, RangeInput{zeros}, 1, 0, 0);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("colour image size"), std::string::npos) << r.error().what();

  r = seg.process({1296, 964}, RangeInput{zeros, std::nanf("")}, 1, 0, 0);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("unit_mm"), std::string::npos);

  r = seg.process({1296, 964}, RangeInput{zeros}, 1, 0, 0);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->empty());
  const cv::Mat saturated(144, 176, CV_16UC1, cv::Scalar(0xffff));
  r = seg.process({1296, 964}, RangeInput{saturated}, 1, 0, 0);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->empty());
  const cv::Mat too_far(144, 176, CV_16UC1, cv::Scalar(20000));
  r = seg.process({1296, 964}, RangeInput{too_far}, 1, 0, 0);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->empty());
  const cv::Mat nan_metres(144, 176, CV_32FC1, cv::Scalar(std::nan("")));
  r = seg.process({1296, 964}, RangeInput{nan_metres}, 1, 0, 0);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->empty());
  EXPECT_EQ(seg.stats().all_invalid, 3u);
  EXPECT_EQ(seg.stats().bad_input, 4u);

  // A 1x1 range image and a non-continuous ROI view must work.
  const cv::Mat one(1, 1, CV_16UC1, cv::Scalar(1000));
  r = seg.process({1296, 964}, RangeInput{one}, 1, 0, 0);
  ASSERT_TRUE(r);
  synthetic::Options o;
  o.objects = {Object{3000, 900, 800, 0, 0}};
  const auto scene = make_scene(o);
  const cv::Mat roi = scene.range_mm(cv::Rect(10, 10, 150, 120));
  r = seg.process({1296, 964}, RangeInput{roi}, 1, 0, 0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->size(), 1u);

  // Pinhole calibration for another image size.
  const PinholeIntrinsics k{525, 525, 319.5, 239.5, 640, 480};
  auto cal = make_pinhole(k, k, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0});
  ASSERT_TRUE(cal);
  Segmenter pin(SegmenterOptions{}, *cal);
  r = pin.process({1296, 964}, RangeInput{scene.range_mm}, 1, 0, 0);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("intrinsics"), std::string::npos) << r.error().what();
}

TEST(Segmenter, OptionValidation) {
  SegmenterOptions o;
  EXPECT_TRUE(validate(o));
  o.bins = 0;
  EXPECT_FALSE(validate(o));
  o = {};
  o.bins = 65;
  EXPECT_FALSE(validate(o));
  o = {};
  o.max_range_mm = o.min_range_mm;
  auto e = validate(o);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("range ["), std::string::npos);
  o = {};
  o.max_area_fraction = 0;
  EXPECT_FALSE(validate(o));
  o = {};
  o.merge_gap_mm = std::nanf("");
  EXPECT_FALSE(validate(o));
  o = {};
  o.min_area_px = 0;
  EXPECT_FALSE(validate(o));
  Segmenter seg(SegmenterOptions{}, Calibration{});
  o = {};
  o.morph_open = -1;
  EXPECT_FALSE(seg.set_options(o));
  EXPECT_EQ(seg.options().morph_open, 0);  // unchanged on error
  o.morph_open = 2;
  o.bins = 4;
  EXPECT_TRUE(seg.set_options(o));
  EXPECT_EQ(seg.options().bins, 4);
  Calibration bad;
  bad.mode = Calibration::Mode::linear;
  bad.scale_x = 0;
  EXPECT_FALSE(seg.set_calibration(bad));
  EXPECT_THROW(Segmenter(SegmenterOptions{.bins = 0}, Calibration{}), std::invalid_argument);
}

}  // namespace
}  // namespace rangesift::segment
