// Scalar reference kernels: the obvious loops, used by tests to check the SIMD
// versions and as documentation of exactly what each kernel computes.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "sift/kernels.hpp"

namespace rangesift::sift {
namespace {

// Gaussian support in standard deviations, as OpenCV. Tried 3: a quarter less blur work, but single-octave
// precision on graf 1->2 fell by 0.024 (below VLFeat - 0.02), so 4 stays.
constexpr double kRadiusPerSigma = 4.0;

int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * n - 2 - i;
  }
  return i;
}

void u8_to_float_rows(const std::uint8_t* src, std::ptrdiff_t stride, Plane& dst, int y0, int y1) {
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* s = src + y * stride;
    float* d = dst.row(y);
    for (int x = 0; x < dst.width(); ++x) d[x] = static_cast<float>(s[x]);
  }
}

void upsample2x_rows(const Plane& src, Plane& dst, KernelScratch& scratch, int y0, int y1) {
  // Bilinear with pixel centres aligned (OpenCV INTER_LINEAR): output pixel X samples input X / 2 - 0.25, so
  // every output pixel gets the same 3:1 blend and the blur is uniform over the image.
  const int w = src.width(), h = src.height();
  scratch.row.resize(w + 2, 1);
  float* v = scratch.row.row(0) + 1;
  for (int yy = y0; yy < y1; ++yy) {
    const int y = yy / 2;
    const int y2 = (yy % 2 == 0) ? std::max(y - 1, 0) : std::min(y + 1, h - 1);
    const float* a = src.row(y);
    const float* b = src.row(y2);
    for (int x = 0; x < w; ++x) v[x] = 0.75f * a[x] + 0.25f * b[x];
    v[-1] = v[0];
    v[w] = v[w - 1];
    float* o = dst.row(yy);
    for (int x = 0; x < w; ++x) {
      o[2 * x] = 0.75f * v[x] + 0.25f * v[x - 1];
      o[2 * x + 1] = 0.75f * v[x] + 0.25f * v[x + 1];
    }
  }
}

void downsample2x(const Plane& src, Plane& dst) {
  const int w = src.width() / 2, h = src.height() / 2;
  dst.resize(w, h);
  for (int y = 0; y < h; ++y) {
    const float* s = src.row(2 * y);
    float* d = dst.row(y);
    for (int x = 0; x < w; ++x) d[x] = s[2 * x];
  }
}

void gaussian_blur_rows(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog,
                        int y0, int y1) {
  const int w = src.width(), h = src.height(), r = kernel.radius();
  const float* k = kernel.taps.data();
  scratch.row.resize(w, 1);
  float* tmp = scratch.row.row(0);
  for (int y = y0; y < y1; ++y) {
    // Vertical pass into one row, then the horizontal pass from it: the working
    // set stays in cache.
    for (int x = 0; x < w; ++x) {
      float acc = k[0] * src.row(y)[x];
      for (int t = 1; t <= r; ++t) acc += k[t] * (src.row(reflect101(y - t, h))[x] + src.row(reflect101(y + t, h))[x]);
      tmp[x] = acc;
    }
    float* d = dst.row(y);
    for (int x = 0; x < w; ++x) {
      float acc = k[0] * tmp[x];
      for (int t = 1; t <= r; ++t) acc += k[t] * (tmp[reflect101(x - t, w)] + tmp[reflect101(x + t, w)]);
      d[x] = acc;
    }
    if (dog) {
      const float* c = src.row(y);
      float* g = dog->row(y);
      for (int x = 0; x < w; ++x) g[x] = d[x] - c[x];
    }
  }
}

void gaussian_blur(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog) {
  dst.resize(src.width(), src.height());
  if (dog) dog->resize(src.width(), src.height());
  gaussian_blur_rows(src, dst, kernel, scratch, dog, 0, src.height());
}

void subtract_rows(const Plane& a, const Plane& b, Plane& out, int y0, int y1) {
  for (int y = y0; y < y1; ++y) {
    const float* pa = a.row(y);
    const float* pb = b.row(y);
    float* po = out.row(y);
    for (int x = 0; x < a.width(); ++x) po[x] = pa[x] - pb[x];
  }
}

void find_extrema_row(const Plane& prev, const Plane& cur, const Plane& next, int y, int x0, int x1, float threshold,
                      std::vector<int>& xs) {
  const Plane* layers[3] = {&prev, &cur, &next};
  for (int x = x0; x < x1; ++x) {
    const float v = cur.at(y, x);
    if (!(std::abs(v) > threshold)) continue;
    bool is_max = v > 0, is_min = v < 0;
    for (const Plane* p : layers) {
      for (int dy = -1; dy <= 1; ++dy) {
        const float* row = p->row(y + dy);
        for (int dx = -1; dx <= 1; ++dx) {
          const float n = row[x + dx];
          is_max = is_max && v >= n;
          is_min = is_min && v <= n;
        }
      }
    }
    if (is_max || is_min) xs.push_back(x);
  }
}

void find_extrema_layers_row(const Plane* dog, int layers, int y, int x0, int x1, float threshold,
                             std::vector<int>* xs) {
  for (int l = 1; l <= layers; ++l) find_extrema_row(dog[l - 1], dog[l], dog[l + 1], y, x0, x1, threshold, xs[l - 1]);
}

void descriptor_accumulate(const Plane& img, const DescriptorGeometry& g, DescriptorScratch& scratch, float* hist) {
  descriptor_accumulate_scalar(img, g, scratch, hist);
}

}  // namespace

GaussKernel make_gauss_kernel(double sigma) {
  const int radius = std::max(1, static_cast<int>(std::lround(kRadiusPerSigma * sigma)));
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
  GaussKernel kernel;
  kernel.taps.reserve(static_cast<std::size_t>(radius) + 1);
  for (int i = 0; i <= radius; ++i)
    kernel.taps.push_back(static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / sum));
  return kernel;
}

float atan2_positive(float y, float x) {
  // Minimax odd polynomial for atan on [0, 1], then octant folding (the classic
  // fastAtan2 construction).
  constexpr float p1 = 0.9997878412794807f, p3 = -0.3258083974640975f, p5 = 0.1555786518463281f,
                  p7 = -0.04432655554792128f;
  constexpr float pi = std::numbers::pi_v<float>;
  const float ax = std::abs(x), ay = std::abs(y);
  const float mn = std::min(ax, ay), mx = std::max(ax, ay);
  const float a = mn / (mx + 1e-30f);
  const float s = a * a;
  float r = ((p7 * s + p5) * s + p3) * s * a + p1 * a;
  if (ay > ax) r = 0.5f * pi - r;
  if (x < 0) r = pi - r;
  if (y < 0) r = 2.f * pi - r;
  if (r >= 2.f * pi) r -= 2.f * pi;
  return r;
}

const Kernels& scalar_kernels() {
  static constexpr Kernels kScalar{u8_to_float_rows,        upsample2x_rows,       downsample2x,
                                   gaussian_blur,           subtract_rows,         find_extrema_row,
                                   find_extrema_layers_row, descriptor_accumulate, orientation_histogram_scalar,
                                   gaussian_blur_rows};
  return kScalar;
}

}  // namespace rangesift::sift
