// Unit tests of our SIFT: input validation, kernels against the scalar
// reference, synthetic geometry (blob position and scale, 90-degree rotation),
// determinism and buffer reuse.
#include "sift/sifter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "sift/kernels.hpp"
#include "support/counting_allocator.hpp"

// Counts heap allocations (operator new and the malloc family: planes come from Highway's AllocateAligned) while
// armed: a warm Sifter call, or any call of a reserved one within its capacity, must not allocate.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void rangesift::testing::on_allocation(AllocKind) noexcept {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

namespace rangesift::sift {
namespace {

cv::Mat textured(int w, int h, unsigned seed) {
  // Smooth random texture with blob- and corner-like structure at several
  // scales.
  cv::Mat noise(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat a, b, out;
  cv::GaussianBlur(noise, a, cv::Size(), 2.0);
  cv::GaussianBlur(noise, b, cv::Size(), 6.0);
  cv::Mat mix = 3.0 * (a - 127.0) + 6.0 * (b - 127.0) + 127.0;
  mix.convertTo(out, CV_8U);
  return out;
}

TEST(SiftOptions, ValidateNamesTheField) {
  EXPECT_TRUE(validate(SiftOptions{}));
  SiftOptions o;
  o.first_octave = -2;
  ASSERT_FALSE(validate(o));
  EXPECT_NE(validate(o).error().what().find("first_octave -2"), std::string::npos);
  o = {};
  o.intervals = 0;
  EXPECT_NE(validate(o).error().what().find("intervals 0"), std::string::npos);
  o = {};
  o.threads = 0;
  EXPECT_NE(validate(o).error().what().find("threads 0"), std::string::npos);
  o = {};
  o.max_keypoints = -1;
  EXPECT_FALSE(validate(o));
  Sifter s;
  EXPECT_FALSE(s.set_options(o));
  EXPECT_EQ(s.options().max_keypoints, 0);  // refused options leave the old ones
}

TEST(Sifter, RejectsBadImages) {
  Sifter sifter;
  Features f;
  auto r = sifter.process(cv::Mat(), f);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("empty"), std::string::npos);
  r = sifter.process(cv::Mat(15, 100, CV_8UC1, cv::Scalar(0)), f);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("100x15 too small"), std::string::npos);
  r = sifter.process(cv::Mat(64, 64, CV_16UC1, cv::Scalar(0)), f);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), Errc::unsupported);
  r = sifter.process(cv::Mat(64, 64, CV_8UC4, cv::Scalar(0)), f);
  EXPECT_FALSE(r);
  r = sifter.process(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0)), f, cv::Mat(32, 32, CV_8UC1));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("mask"), std::string::npos);
  // The smallest accepted image works, and a flat image has no keypoints.
  ASSERT_TRUE(sifter.process(cv::Mat(16, 16, CV_8UC1, cv::Scalar(7)), f));
  EXPECT_EQ(f.size(), 0u);
}

TEST(Kernels, SimdMatchesScalarReference) {
  const Kernels& s = scalar_kernels();
  const Kernels& v = simd_kernels();
  for (cv::Size size : {cv::Size(37, 23), cv::Size(16, 16), cv::Size(200, 131)}) {
    cv::Mat img = textured(size.width, size.height, 3);
    Plane a, b;
    a.resize(img.cols, img.rows);
    s.u8_to_float_rows(img.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(img.step[0]), a, 0, img.rows);
    b.resize(img.cols, img.rows);
    v.u8_to_float_rows(img.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(img.step[0]), b, 0, img.rows);
    auto max_diff = [](const Plane& p, const Plane& q) {
      float m = 0;
      EXPECT_EQ(p.width(), q.width());
      EXPECT_EQ(p.height(), q.height());
      for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x) m = std::max(m, std::abs(p.at(y, x) - q.at(y, x)));
      return m;
    };
    EXPECT_EQ(max_diff(a, b), 0.f);
    KernelScratch sa0;
    Plane ua, ub, ga, gb, da, db;
    // In two bands (as the sweep makes them), against the scalar reference in one.
    ua.resize(2 * a.width(), 2 * a.height());
    ub.resize(2 * a.width(), 2 * a.height());
    s.upsample2x_rows(a, ua, sa0, 0, ua.height());
    v.upsample2x_rows(a, ub, sa0, 0, 7);
    v.upsample2x_rows(a, ub, sa0, 7, ub.height());
    EXPECT_EQ(max_diff(ua, ub), 0.f);
    KernelScratch sa, sb;
    // Every radius 1..17 (radius = 4 sigma): AVX-512 takes its aligned horizontal pass up to 15.
    for (int radius = 1; radius <= 17; ++radius) {
      const double sigma = radius / 4.0;
      const GaussKernel k = make_gauss_kernel(sigma);
      ASSERT_EQ(k.radius(), radius);
      s.gaussian_blur(ua, ga, k, sa, &da);
      v.gaussian_blur(ua, gb, k, sb, &db);
      EXPECT_LT(max_diff(da, db), 1e-3f);
      EXPECT_LT(max_diff(ga, gb), 1e-3f) << "sigma " << sigma << " size " << size;
    }
    s.subtract_rows(ga, ua, da, 0, ga.height());
    v.subtract_rows(ga, ua, db, 0, 5);  // in two bands, as the sweep makes them
    v.subtract_rows(ga, ua, db, 5, ga.height());
    EXPECT_EQ(max_diff(da, db), 0.f);
    Plane da2, db2;
    s.downsample2x(ga, da2);
    v.downsample2x(ga, db2);
    EXPECT_EQ(da2.width(), ga.width() / 2);
    EXPECT_EQ(da2.at(3, 4), ga.at(6, 8));
    EXPECT_EQ(max_diff(da2, db2), 0.f);  // every column, the vector part and the tail
  }
}

TEST(Kernels, AtanIsAccurate) {
  for (int i = 0; i < 3600; ++i) {
    const double a = i * 2 * M_PI / 3600 + 1e-4;
    const float y = static_cast<float>(std::sin(a) * 3), x = static_cast<float>(std::cos(a) * 3);
    double expect = std::atan2(y, x);
    if (expect < 0) expect += 2 * M_PI;
    double err = std::abs(atan2_positive(y, x) - expect);
    err = std::min(err, 2 * M_PI - err);
    EXPECT_LT(err, 2e-4) << a;
  }
}

TEST(Kernels, ExtremaSimdMatchesScalar) {
  cv::Mat img = textured(97, 61, 11);
  Plane p[3];
  const Kernels& s = scalar_kernels();
  const Kernels& v = simd_kernels();
  for (int i = 0; i < 3; ++i) {
    cv::Mat f = textured(97, 61, 20 + static_cast<unsigned>(i));
    p[i].resize(f.cols, f.rows);
    s.u8_to_float_rows(f.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(f.step[0]), p[i], 0, f.rows);
    for (int y = 0; y < 61; ++y)
      for (int x = 0; x < 97; ++x) p[i].row(y)[x] -= 127.f;
  }
  std::size_t total = 0;
  for (int y = 1; y < 60; ++y) {
    std::vector<int> a, b;
    s.find_extrema_row(p[0], p[1], p[2], y, 1, 96, 1.f, a);
    v.find_extrema_row(p[0], p[1], p[2], y, 1, 96, 1.f, b);
    EXPECT_EQ(a, b) << "row " << y;
    total += a.size();
  }
  EXPECT_GT(total, 5u);
}

TEST(Kernels, ExtremaOfAllLayersSimdMatchesScalarPerLayer) {
  // The all-layers search shares each plane's 3x3 extremes between layers: it must find exactly what the per-layer
  // scalar search finds, for every layer count (S + 2 planes).
  Plane p[6];
  const Kernels& s = scalar_kernels();
  const Kernels& v = simd_kernels();
  for (int i = 0; i < 6; ++i) {
    cv::Mat f = textured(83, 47, 40 + static_cast<unsigned>(i));
    p[i].resize(f.cols, f.rows);
    s.u8_to_float_rows(f.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(f.step[0]), p[i], 0, f.rows);
    for (int y = 0; y < 47; ++y)
      for (int x = 0; x < 83; ++x) p[i].row(y)[x] -= 127.f;
  }
  for (int layers = 1; layers <= 4; ++layers) {
    std::size_t total = 0;
    for (int y = 1; y < 46; ++y) {
      std::vector<int> got[4], want[4];
      v.find_extrema_layers_row(p, layers, y, 1, 82, 1.f, got);
      for (int l = 1; l <= layers; ++l) {
        s.find_extrema_row(p[l - 1], p[l], p[l + 1], y, 1, 82, 1.f, want[l - 1]);
        EXPECT_EQ(got[l - 1], want[l - 1]) << "layers " << layers << " layer " << l << " row " << y;
        total += want[l - 1].size();
      }
    }
    EXPECT_GT(total, 5u) << layers;
  }
}

TEST(Kernels, DescriptorHistogramSimdMatchesScalar) {
  // Windows at many positions, angles and scales, some clipped by the image edge: the SIMD histogram (spatial
  // weights recombined per window) must equal the scalar reference's up to rounding.
  cv::Mat img = textured(120, 90, 5);
  Plane f;
  const Kernels& s = scalar_kernels();
  f.resize(img.cols, img.rows);
  s.u8_to_float_rows(img.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(img.step[0]), f, 0, img.rows);
  DescriptorScratch scratch;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ux(2.f, 117.f), uy(2.f, 87.f), us(1.6f, 6.f), ua(0.f, 6.2831f);
  constexpr int n = kDescBins + 2;
  for (int t = 0; t < 300; ++t) {
    // Axis-aligned angles first: one of the rotation's slopes is 0 or nearly 0 there (the row spans' edge cases).
    constexpr float kAxis[] = {0.f, 1.5707964f, 3.1415927f, 4.712389f};
    const float x = ux(rng), y = uy(rng), scale = us(rng), angle = t < 4 ? kAxis[t] : ua(rng);
    const DescriptorGeometry g = descriptor_geometry(f, x, y, scale, angle, scratch);
    float a[kDescHistLen] = {}, b[kDescHistLen] = {};
    descriptor_accumulate_scalar(f, g, scratch, a);
    simd_kernels().descriptor_accumulate(f, g, scratch, b);
    double total = 0, worst = 0;
    for (int cell = 0; cell < kDescWidth * kDescWidth; ++cell) {
      // The 4x4 cells descriptor_finish reads; the scalar path also spills into the guard cells around them.
      const int c = (cell / kDescWidth + 1) * (kDescWidth + 2) + cell % kDescWidth + 1;
      for (int k = 0; k < kDescBins; ++k) {
        // The scalar path spills bin 7's upper neighbour into guard bin 8; the SIMD one wraps it into bin 0.
        const float ref = a[c * n + k] + (k < 2 ? a[c * n + kDescBins + k] : 0.f);
        total += ref;
        worst = std::max(worst, static_cast<double>(std::abs(ref - b[c * n + k])));
      }
    }
    ASSERT_GT(total, 0.0) << t;
    EXPECT_LT(worst, 1e-5 * total) << "window " << t << " at " << x << "," << y << " scale " << scale;
  }
}

TEST(Kernels, OrientationHistogramSimdMatchesScalar) {
  cv::Mat img = textured(150, 110, 9);
  Plane f;
  const Kernels& s = scalar_kernels();
  f.resize(img.cols, img.rows);
  s.u8_to_float_rows(img.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(img.step[0]), f, 0, img.rows);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> ur(0, 109), uc(0, 149), urad(1, kMaxOrientationRadius);
  float wtab[2 * kMaxOrientationRadius + 1 + Plane::kAlign] = {};
  for (int t = 0; t < 300; ++t) {
    OrientationWindow w;
    w.r = ur(rng);
    w.c = uc(rng);
    w.rad = urad(rng);
    for (int i = 0; i <= 2 * w.rad; ++i) wtab[i] = std::exp(-0.02f * static_cast<float>((i - w.rad) * (i - w.rad)));
    w.wtab = wtab;
    w.y0 = std::max(w.r - w.rad, 1);
    w.y1 = std::min(w.r + w.rad, 108);
    w.x0 = std::max(w.c - w.rad, 1);
    w.x1 = std::min(w.c + w.rad, 148);
    float a[kOrientationBins] = {}, b[kOrientationBins] = {};
    orientation_histogram_scalar(f, w, a);
    simd_kernels().orientation_histogram(f, w, b);
    double total = 0, worst = 0;
    for (int k = 0; k < kOrientationBins; ++k) {
      total += a[k];
      worst = std::max(worst, static_cast<double>(std::abs(a[k] - b[k])));
    }
    ASSERT_GT(total, 0.0) << t;
    EXPECT_LT(worst, 1e-5 * total) << "window " << t << " at " << w.r << "," << w.c << " radius " << w.rad;
  }
}

TEST(Kernels, BlurInRowBandsEqualsWholeImageBlur) {
  // The octave sweep makes a blur's rows in bands, in any split: every band must give exactly the whole-image result.
  cv::Mat img = textured(71, 45, 13);
  for (const Kernels* k : {&scalar_kernels(), &simd_kernels()}) {
    Plane src, whole, whole_dog, banded, banded_dog;
    KernelScratch scratch;
    src.resize(img.cols, img.rows);
    k->u8_to_float_rows(img.ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(img.step[0]), src, 0, img.rows);
    const GaussKernel kernel = make_gauss_kernel(2.7);
    k->gaussian_blur(src, whole, kernel, scratch, &whole_dog);
    banded.resize(src.width(), src.height());
    banded_dog.resize(src.width(), src.height());
    for (int y0 = 0, band = 1; y0 < src.height(); y0 += band, band = band % 7 + 2) {
      k->gaussian_blur_rows(src, banded, kernel, scratch, &banded_dog, y0, std::min(src.height(), y0 + band));
    }
    for (int y = 0; y < src.height(); ++y) {
      for (int x = 0; x < src.width(); ++x) {
        ASSERT_EQ(whole.at(y, x), banded.at(y, x)) << y << "," << x;
        ASSERT_EQ(whole_dog.at(y, x), banded_dog.at(y, x)) << y << "," << x;
      }
    }
  }
}

struct Blob {
  double x, y, sigma;
};

cv::Mat blob_image(int w, int h, const Blob& blob) {
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d2 = (x - blob.x) * (x - blob.x) + (y - blob.y) * (y - blob.y);
      img.at<std::uint8_t>(y, x) =
          cv::saturate_cast<std::uint8_t>(30 + 200 * std::exp(-d2 / (2 * blob.sigma * blob.sigma)));
    }
  return img;
}

TEST(Sifter, FindsGaussianBlobAtItsPositionAndScale) {
  for (const Blob blob : {Blob{64.3, 59.6, 4.0}, Blob{70.8, 66.2, 7.0}, Blob{50.5, 61.25, 2.5}}) {
    for (int first_octave : {-1, 0}) {
      SiftOptions o;
      o.first_octave = first_octave;
      Sifter sifter(o);
      Features f;
      ASSERT_TRUE(sifter.process(blob_image(128, 128, blob), f));
      ASSERT_GT(f.size(), 0u);
      // The strongest response is the blob itself.
      const Keypoint* best = &f.keypoints[0];
      for (const Keypoint& k : f.keypoints)
        if (k.response > best->response) best = &k;
      EXPECT_NEAR(best->x, blob.x, 0.5) << "blob sigma " << blob.sigma << " first octave " << first_octave;
      EXPECT_NEAR(best->y, blob.y, 0.5) << "blob sigma " << blob.sigma << " first octave " << first_octave;
      // Keypoint sigma follows Lowe/OpenCV: the lower sigma of the DoG pair. A
      // DoG between s and k s peaks on a Gaussian blob of sigma b at s = b /
      // sqrt(k); the pipeline assumes 0.5 px of camera blur the synthetic image
      // does not have, so b is sqrt(blob^2 - 0.25) in its terms.
      const double expected = std::sqrt(blob.sigma * blob.sigma - 0.25) / std::pow(2.0, 1.0 / (2 * o.intervals));
      EXPECT_NEAR(best->sigma, expected, 0.1 * expected) << "first octave " << first_octave;
      EXPECT_NEAR(best->sigma * std::pow(2.0, 1.0 / (2 * o.intervals)), blob.sigma, 0.1 * blob.sigma);
    }
  }
}

TEST(Sifter, RotationBy90DegreesGivesTheSameDescriptors) {
  cv::Mat img = textured(160, 160, 5), rot;
  cv::rotate(img, rot, cv::ROTATE_90_CLOCKWISE);
  Sifter sifter;
  Features a, b;
  ASSERT_TRUE(sifter.process(img, a));
  ASSERT_TRUE(sifter.process(rot, b));
  ASSERT_GT(a.size(), 50u);
  int compared = 0, close = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Keypoint& k = a.keypoints[i];
    // (x, y) -> (h - 1 - y, x); the orientation turns by -90 degrees (angles
    // are counter-clockwise, y up).
    const float px = static_cast<float>(img.rows - 1) - k.y, py = k.x;
    float want = k.angle - static_cast<float>(M_PI / 2);
    if (want < 0) want += static_cast<float>(2 * M_PI);
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Keypoint& q = b.keypoints[j];
      float da = std::abs(q.angle - want);
      da = std::min(da, static_cast<float>(2 * M_PI) - da);
      if (std::abs(q.x - px) < 0.05f && std::abs(q.y - py) < 0.05f && da < 0.02f) {
        double d2 = 0;
        for (std::size_t t = 0; t < kDescriptorBytes; ++t) {
          const double dd = double(a.descriptor(i)[t]) - double(b.descriptor(j)[t]);
          d2 += dd * dd;
        }
        ++compared;
        // Unit descriptors are 512 long; allow 5 % of that.
        if (std::sqrt(d2) < 0.05 * 512) ++close;
        break;
      }
    }
  }
  EXPECT_GT(compared, static_cast<int>(a.size() / 2));
  EXPECT_GE(close, compared * 95 / 100);
}

TEST(Sifter, DeterministicAndReusesBuffers) {
  cv::Mat img = textured(320, 240, 9);
  cv::Mat colour;
  cv::cvtColor(img, colour, cv::COLOR_GRAY2BGR);
  Sifter sifter;
  Features a, b;
  ASSERT_TRUE(sifter.process(img, a));
  const auto* kp_data = a.keypoints.data();
  ASSERT_TRUE(sifter.process(img, a));  // same size again: the output keeps its storage
  EXPECT_EQ(a.keypoints.data(), kp_data);
  ASSERT_TRUE(sifter.process(colour, b));
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.descriptors, b.descriptors);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x);
    EXPECT_EQ(a.keypoints[i].angle, b.keypoints[i].angle);
  }
  const Sifter::Timing& t = sifter.last_timing();
  EXPECT_GT(t.scale_space, 0);
  EXPECT_GT(t.descriptors, 0);
}

TEST(Sifter, WarmCallsDoNotAllocate) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";

  // The counter itself works (a test that cannot fail is a defect).
  g_allocations = 0;
  g_count_allocations = true;
  auto probe = std::make_unique<std::vector<int>>(100);
  g_count_allocations = false;
  ASSERT_GE(g_allocations.load(), 2);
  for (int threads : {1, 2, 0}) {
    SiftOptions o;
    o.threads = std::max(threads, 1);
    if (threads == 0) o.max_keypoints = 40;  // the strongest-first selection path too
    Sifter sifter(o);
    Features f;
    cv::Mat img = textured(320, 240, 21);
    ASSERT_TRUE(sifter.process(img, f));
    ASSERT_TRUE(sifter.process(img, f));
    g_allocations = 0;
    g_count_allocations = true;
    const bool ok = sifter.process(img, f).has_value();
    g_count_allocations = false;
    ASSERT_TRUE(ok);
    EXPECT_GE(f.size(), 40u);
    EXPECT_EQ(g_allocations.load(), 0) << "threads " << threads;
  }
}

TEST(Sifter, ReservedSifterAllocatesNothingForAnyImageWithinItsCapacity) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";

  // The daemon's case: segments of every size and aspect ratio up to the colour frame, each size seen first on the
  // frame path. A reserved Sifter must not allocate even on the first call at a new size, and must give the same
  // output as one that grew on demand.
  const cv::Mat big = textured(320, 240, 33);
  const cv::Size sizes[] = {{320, 240}, {100, 200}, {320, 60}, {40, 240}, {16, 16}, {250, 230}, {319, 17}, {77, 239}};
  struct Case {
    int first_octave, octaves, threads, max_keypoints;
  };
  for (const Case c : {Case{-1, 0, 1, 0}, Case{-1, 1, 1, 0}, Case{0, 0, 2, 0}, Case{0, 1, 1, 0}, Case{1, 2, 1, 0},
                       Case{-1, 0, 2, 40}}) {
    SiftOptions o;
    o.first_octave = c.first_octave;
    o.octaves = c.octaves;
    o.threads = c.threads;
    o.max_keypoints = c.max_keypoints;
    Sifter reserved(o), grown(o);
    SiftCapacity capacity;
    capacity.max_width = 320;
    capacity.max_height = 240;
    const std::size_t bytes = reserved.reserve(capacity);
    EXPECT_EQ(bytes, reserved.footprint_bytes());
    EXPECT_GT(bytes, (c.first_octave < 0 ? 16u : 4u) * 320 * 240 * sizeof(float));
    Features f, g;
    f.keypoints.reserve(4096);
    f.descriptors.reserve(4096 * kDescriptorBytes);
    for (const cv::Size size : sizes) {
      const cv::Mat img = big(cv::Rect(cv::Point(0, 0), size)).clone();
      g_allocations = 0;
      g_count_allocations = true;
      const bool ok = reserved.process(img, f).has_value();
      g_count_allocations = false;
      ASSERT_TRUE(ok);
      EXPECT_EQ(g_allocations.load(), 0) << size << " first_octave " << c.first_octave << " octaves " << c.octaves;
      ASSERT_TRUE(grown.process(img, g));
      ASSERT_EQ(f.size(), g.size()) << size;
      EXPECT_EQ(f.descriptors, g.descriptors) << size;
      for (std::size_t i = 0; i < f.size(); ++i) {
        EXPECT_EQ(f.keypoints[i].x, g.keypoints[i].x);
        EXPECT_EQ(f.keypoints[i].y, g.keypoints[i].y);
        EXPECT_EQ(f.keypoints[i].sigma, g.keypoints[i].sigma);
        EXPECT_EQ(f.keypoints[i].angle, g.keypoints[i].angle);
      }
    }
    EXPECT_EQ(reserved.growths(), 0u);
    EXPECT_EQ(reserved.footprint_bytes(), bytes);
    EXPECT_GT(grown.growths(), 0u);  // the unreserved one did grow: the counter works
    // Beyond the capacity the buffers grow, and that is counted.
    ASSERT_TRUE(reserved.process(textured(400, 240, 5), f));
    EXPECT_EQ(reserved.growths(), 1u);
  }
}

TEST(Sifter, BitIdenticalAcrossThreadCounts) {
  cv::Mat img = textured(300, 220, 12);
  Features one, many, again;
  SiftOptions o;
  Sifter single(o);
  ASSERT_TRUE(single.process(img, one));
  o.threads = 3;
  Sifter pooled(o);
  ASSERT_TRUE(pooled.process(img, many));
  ASSERT_TRUE(pooled.process(img, again));
  ASSERT_GT(one.size(), 50u);
  ASSERT_EQ(one.size(), many.size());
  EXPECT_EQ(one.descriptors, many.descriptors);
  EXPECT_EQ(many.descriptors, again.descriptors);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one.keypoints[i].x, many.keypoints[i].x);
    EXPECT_EQ(one.keypoints[i].y, many.keypoints[i].y);
    EXPECT_EQ(one.keypoints[i].sigma, many.keypoints[i].sigma);
    EXPECT_EQ(one.keypoints[i].angle, many.keypoints[i].angle);
  }
  // Changing the thread count on a live Sifter rebuilds its pool.
  ASSERT_TRUE(pooled.set_options(SiftOptions{}));
  ASSERT_TRUE(pooled.process(img, again));
  EXPECT_EQ(one.descriptors, again.descriptors);
}

TEST(Sifter, RowRingsGiveTheSameOutputAsWholePlanes) {
  // The sweep keeps the float and up-sampled input, the DoGs and the scratch Gaussian images as row rings; a ring row
  // overwritten too early would change keypoints or descriptors. Kernel radii from sigma 0.6 to 8 and 1 to 10
  // intervals set the ring sizes; short, tall and wide images put the rings at, above and below the image height.
  struct Case {
    int first_octave, octaves, intervals;
    float sigma;
    bool scalar;
  };
  const Case cases[] = {{-1, 0, 3, 1.6f, false}, {0, 1, 3, 1.6f, false},   {1, 0, 3, 1.6f, false},
                        {0, 0, 1, 1.6f, false},  {-1, 0, 10, 1.6f, false}, {0, 2, 5, 8.f, false},
                        {0, 1, 3, 0.6f, false},  {-1, 2, 3, 1.6f, true}};
  const cv::Mat images[] = {textured(200, 150, 21), textured(48, 400, 22), textured(400, 40, 23)};
  std::size_t compared = 0;
  for (const Case& c : cases) {
    SiftOptions o;
    o.first_octave = c.first_octave;
    o.octaves = c.octaves;
    o.intervals = c.intervals;
    o.sigma = c.sigma;
    o.scalar_reference = c.scalar;
    Sifter rings(o);
    o.whole_planes = true;
    Sifter whole(o);
    SiftCapacity capacity;
    capacity.max_width = 400;
    capacity.max_height = 400;
    EXPECT_LT(rings.reserve(capacity), whole.reserve(capacity)) << "the rings are in use";
    for (const cv::Mat& img : images) {
      Features a, b;
      ASSERT_TRUE(rings.process(img, a));
      ASSERT_TRUE(whole.process(img, b));
      const std::string where = std::to_string(img.cols) + "x" + std::to_string(img.rows) + " first_octave " +
                                std::to_string(c.first_octave) + " intervals " + std::to_string(c.intervals) +
                                " sigma " + std::to_string(c.sigma);
      ASSERT_EQ(a.size(), b.size()) << where;
      EXPECT_EQ(a.descriptors, b.descriptors) << where;
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x) << where;
        EXPECT_EQ(a.keypoints[i].y, b.keypoints[i].y) << where;
        EXPECT_EQ(a.keypoints[i].sigma, b.keypoints[i].sigma) << where;
        EXPECT_EQ(a.keypoints[i].angle, b.keypoints[i].angle) << where;
      }
      compared += a.size();
    }
  }
  EXPECT_GT(compared, 1000u);
}

TEST(Sifter, ScalarReferenceAgreesWithSimd) {
  cv::Mat img = textured(200, 150, 4);
  SiftOptions o;
  Sifter simd(o);
  o.scalar_reference = true;
  Sifter scalar(o);
  Features a, b;
  ASSERT_TRUE(simd.process(img, a));
  ASSERT_TRUE(scalar.process(img, b));
  ASSERT_GT(a.size(), 30u);
  // FMA rounding may flip a borderline candidate; the rest must coincide.
  EXPECT_NEAR(static_cast<double>(a.size()), static_cast<double>(b.size()), 0.03 * a.size() + 2);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (std::abs(a.keypoints[i].x - b.keypoints[j].x) < 1e-2f &&
          std::abs(a.keypoints[i].y - b.keypoints[j].y) < 1e-2f &&
          std::abs(a.keypoints[i].angle - b.keypoints[j].angle) < 1e-2f) {
        int worst = 0;
        for (std::size_t t = 0; t < kDescriptorBytes; ++t)
          worst = std::max(worst, std::abs(int(a.descriptor(i)[t]) - int(b.descriptor(j)[t])));
        if (worst <= 2) ++same;
        break;
      }
    }
  }
  EXPECT_GE(same, static_cast<int>(a.size() * 95 / 100));
}

TEST(Sifter, OctaveControlAndLimits) {
  cv::Mat img = textured(256, 192, 8);
  Features all, one, limited, masked;
  SiftOptions o;
  o.first_octave = 0;
  Sifter full(o);
  ASSERT_TRUE(full.process(img, all));
  o.octaves = 1;
  Sifter single(o);
  ASSERT_TRUE(single.process(img, one));
  ASSERT_GT(one.size(), 0u);
  EXPECT_LT(one.size(), all.size());
  for (const Keypoint& k : one.keypoints) EXPECT_EQ(k.octave, 0);
  o.octaves = 0;
  o.max_keypoints = 10;
  Sifter top(o);
  ASSERT_TRUE(top.process(img, limited));
  ASSERT_EQ(limited.size(), 10u);
  for (std::size_t i = 1; i < limited.size(); ++i)
    EXPECT_GE(limited.keypoints[i - 1].response, limited.keypoints[i].response);
  float strongest = 0;
  for (const Keypoint& k : all.keypoints) strongest = std::max(strongest, k.response);
  EXPECT_EQ(limited.keypoints[0].response, strongest);
  // A mask keeps only keypoints over its non-zero part.
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 128, 192)).setTo(255);
  ASSERT_TRUE(full.process(img, masked, mask));
  ASSERT_GT(masked.size(), 0u);
  EXPECT_LT(masked.size(), all.size());
  for (const Keypoint& k : masked.keypoints) EXPECT_LT(k.x, 128.5f);
  // first_octave 1 starts at half resolution.
  o = {};
  o.first_octave = 1;
  Sifter half(o);
  Features h;
  ASSERT_TRUE(half.process(img, h));
  for (const Keypoint& k : h.keypoints) EXPECT_GE(k.octave, 1);
}

}  // namespace
}  // namespace rangesift::sift
