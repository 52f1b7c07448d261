#include "sift/keypoint_ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hwy/cache_control.h"
#include "sift/kernels.hpp"

namespace rangesift::sift {
namespace {

constexpr int kMaxInterpSteps = 5;
static_assert(kRefineRowReach > kMaxInterpSteps + 1, "refinement reads beyond the rows the search waits for");
constexpr float kOriSigmaFactor = 1.5f;  // orientation window: Gaussian of 1.5 sigma
constexpr float kOriRadiusFactor = 3.f * kOriSigmaFactor;
constexpr float kOriPeakRatio = 0.8f;
constexpr float kDescScale = 3.f;  // cell width in sigmas
constexpr float kDescMagThreshold = 0.2f;
constexpr float kDescIntFactor = 512.f;
constexpr float kTwoPi = 2.f * std::numbers::pi_v<float>;

// 3x3 solve by Cramer's rule: small, branch-free enough, and deterministic.
// Returns false if singular.
bool solve3(const float h[3][3], const float b[3], float x[3]) {
  const float det = h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) -
                    h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0]) +
                    h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0]);
  if (!(std::abs(det) > std::numeric_limits<float>::min())) return false;
  const float inv = 1.f / det;
  x[0] = (b[0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) - h[0][1] * (b[1] * h[2][2] - h[1][2] * b[2]) +
          h[0][2] * (b[1] * h[2][1] - h[1][1] * b[2])) *
         inv;
  x[1] = (h[0][0] * (b[1] * h[2][2] - h[1][2] * b[2]) - b[0] * (h[1][0] * h[2][2] - h[1][2] * h[2][0]) +
          h[0][2] * (h[1][0] * b[2] - b[1] * h[2][0])) *
         inv;
  x[2] = (h[0][0] * (h[1][1] * b[2] - b[1] * h[2][1]) - h[0][1] * (h[1][0] * b[2] - b[1] * h[2][0]) +
          b[0] * (h[1][0] * h[2][1] - h[1][1] * h[2][0])) *
         inv;
  return true;
}

}  // namespace

bool refine_extremum(std::span<const Plane> dog, const RefineParams& params, int layer, int r, int c, Candidate& out) {
  // DoG values are on the 0..255 scale; derivatives are expressed on the 0..1
  // scale as in OpenCV.
  constexpr float img_scale = 1.f / 255.f;
  constexpr float deriv_scale = img_scale * 0.5f;
  constexpr float second_scale = img_scale;
  constexpr float cross_scale = img_scale * 0.25f;
  const int intervals = params.intervals;
  const int rows = dog[0].height(), cols = dog[0].width();

  float xi = 0, xr = 0, xc = 0;
  float grad[3] = {};
  for (int step = 0; step < kMaxInterpSteps; ++step) {
    const Plane& img = dog[static_cast<std::size_t>(layer)];
    const Plane& prev = dog[static_cast<std::size_t>(layer - 1)];
    const Plane& next = dog[static_cast<std::size_t>(layer + 1)];
    const float v2 = img.at(r, c) * 2.f;
    grad[0] = (img.at(r, c + 1) - img.at(r, c - 1)) * deriv_scale;
    grad[1] = (img.at(r + 1, c) - img.at(r - 1, c)) * deriv_scale;
    grad[2] = (next.at(r, c) - prev.at(r, c)) * deriv_scale;
    const float dxx = (img.at(r, c + 1) + img.at(r, c - 1) - v2) * second_scale;
    const float dyy = (img.at(r + 1, c) + img.at(r - 1, c) - v2) * second_scale;
    const float dss = (next.at(r, c) + prev.at(r, c) - v2) * second_scale;
    const float dxy =
        (img.at(r + 1, c + 1) - img.at(r + 1, c - 1) - img.at(r - 1, c + 1) + img.at(r - 1, c - 1)) * cross_scale;
    const float dxs = (next.at(r, c + 1) - next.at(r, c - 1) - prev.at(r, c + 1) + prev.at(r, c - 1)) * cross_scale;
    const float dys = (next.at(r + 1, c) - next.at(r - 1, c) - prev.at(r + 1, c) + prev.at(r - 1, c)) * cross_scale;
    const float hess[3][3] = {{dxx, dxy, dxs}, {dxy, dyy, dys}, {dxs, dys, dss}};
    float x[3];
    if (!solve3(hess, grad, x)) return false;
    xc = -x[0];
    xr = -x[1];
    xi = -x[2];
    constexpr float kHuge = static_cast<float>(std::numeric_limits<int>::max() / 3);
    if (std::abs(xi) > kHuge || std::abs(xr) > kHuge || std::abs(xc) > kHuge) return false;
    // VLFeat's fit: step one pixel towards a far offset, never change layer, keep the last fit. On the Oxford
    // pairs this repeats better than OpenCV's (move in scale too, drop what has not converged after 5 steps).
    const int dc = xc > 0.6f ? 1 : xc < -0.6f ? -1 : 0;
    const int dr = xr > 0.6f ? 1 : xr < -0.6f ? -1 : 0;
    if (dc == 0 && dr == 0) break;
    c += dc;
    r += dr;
    if (c < kImageBorder || c >= cols - kImageBorder || r < kImageBorder || r >= rows - kImageBorder) return false;
  }
  if (!(std::abs(xc) < 1.5f && std::abs(xr) < 1.5f && std::abs(xi) < 1.5f)) return false;

  const Plane& img = dog[static_cast<std::size_t>(layer)];
  const Plane& prev = dog[static_cast<std::size_t>(layer - 1)];
  const Plane& next = dog[static_cast<std::size_t>(layer + 1)];
  grad[0] = (img.at(r, c + 1) - img.at(r, c - 1)) * deriv_scale;
  grad[1] = (img.at(r + 1, c) - img.at(r - 1, c)) * deriv_scale;
  grad[2] = (next.at(r, c) - prev.at(r, c)) * deriv_scale;
  const float t = grad[0] * xc + grad[1] * xr + grad[2] * xi;
  const float contrast = img.at(r, c) * img_scale + t * 0.5f;
  if (std::abs(contrast) * static_cast<float>(intervals) < params.contrast_threshold) return false;

  const float v2 = img.at(r, c) * 2.f;
  const float dxx = (img.at(r, c + 1) + img.at(r, c - 1) - v2) * second_scale;
  const float dyy = (img.at(r + 1, c) + img.at(r - 1, c) - v2) * second_scale;
  const float dxy =
      (img.at(r + 1, c + 1) - img.at(r + 1, c - 1) - img.at(r - 1, c + 1) + img.at(r - 1, c - 1)) * cross_scale;
  const float tr = dxx + dyy;
  const float det = dxx * dyy - dxy * dxy;
  const float e = params.edge_threshold;
  if (det <= 0 || tr * tr * e >= (e + 1) * (e + 1) * det) return false;

  out.layer = layer;
  out.r = r;
  out.c = c;
  out.x = static_cast<float>(c) + xc;
  out.y = static_cast<float>(r) + xr;
  out.xi = xi;
  out.scale = params.sigma * std::pow(2.f, (static_cast<float>(layer) + xi) / static_cast<float>(intervals));
  out.response = std::abs(contrast);
  return true;
}

void gradient_at(const Plane& img, int y, int x, float& mag, float& ori) {
  const float dx = img.at(y, x + 1) - img.at(y, x - 1);
  const float dy = img.at(y - 1, x) - img.at(y + 1, x);
  mag = std::sqrt(dx * dx + dy * dy);
  ori = atan2_positive(dy, dx);
}

void orientation_histogram_scalar(const Plane& img, const OrientationWindow& w, float* hist) {
  constexpr int n = kOrientationBins;
  const float bins_per_rad = static_cast<float>(n) / kTwoPi;
  for (int y = w.y0; y <= w.y1; ++y) {
    const float wy = w.wtab[y - w.r + w.rad];
    for (int x = w.x0; x <= w.x1; ++x) {
      float m = 0, o = 0;
      gradient_at(img, y, x, m, o);
      int bin = static_cast<int>(bins_per_rad * o + 0.5f);  // o >= 0: truncation rounds
      if (bin >= n) bin -= n;
      hist[bin] += wy * w.wtab[x - w.c + w.rad] * m;
    }
  }
}

namespace {
// orientations()'s window of (r, c, scale) in img, inside the one-pixel frame (no weight table yet).
OrientationWindow orientation_window(const Plane& img, int r, int c, float scale) {
  OrientationWindow win;
  win.r = r;
  win.c = c;
  win.rad = std::min(static_cast<int>(std::lround(kOriRadiusFactor * scale)), kMaxOrientationRadius);
  win.y0 = std::max(r - win.rad, 1);
  win.y1 = std::min(r + win.rad, img.height() - 2);
  win.x0 = std::max(c - win.rad, 1);
  win.x1 = std::min(c + win.rad, img.width() - 2);
  return win;
}
}  // namespace

void prefetch_orientation_window(const Plane& img, int r, int c, float scale) {
  constexpr int kRows = 4;  // OrientationHistogram prefetches the later rows itself
  const OrientationWindow win = orientation_window(img, r, c, scale);
  // The window's first rows, with the row above and below them and a column either side (the central differences).
  const int y1 = std::min(win.y0 + kRows - 1, win.y1) + 1;
  for (int y = win.y0 - 1; y <= y1; ++y) {
    for (int x = win.x0 - 1; x <= win.x1 + 1 + 15; x += 16) hwy::Prefetch(img.row(y) + x);
  }
}

int orientations(const Plane& img, int r, int c, float scale, std::array<float, kOrientationBins>& angles,
                 OrientationHistogramFn histogram) {
  constexpr int n = kOrientationBins;
  const float sigma = kOriSigmaFactor * scale;
  const float exp_scale = -1.f / (2.f * sigma * sigma);
  OrientationWindow win = orientation_window(img, r, c, scale);
  // Gaussian weight exp(-(i^2+j^2)/2s^2) is separable: one table serves rows
  // and columns.
  // Padded by a vector's worth: SIMD histograms read whole vectors past the window's last column (and ignore them).
  float wtab[kMaxOrientationRadius * 2 + 1 + Plane::kAlign] = {};
  for (int i = -win.rad; i <= win.rad; ++i) wtab[i + win.rad] = std::exp(static_cast<float>(i * i) * exp_scale);
  win.wtab = wtab;

  float raw[n + 4] = {};
  float* temp = raw + 2;
  histogram(img, win, temp);
  temp[-1] = temp[n - 1];
  temp[-2] = temp[n - 2];
  temp[n] = temp[0];
  temp[n + 1] = temp[1];
  float hist[n];
  float maxval = 0;
  for (int i = 0; i < n; ++i) {
    hist[i] = (temp[i - 2] + temp[i + 2]) * (1.f / 16.f) + (temp[i - 1] + temp[i + 1]) * (4.f / 16.f) +
              temp[i] * (6.f / 16.f);
    maxval = std::max(maxval, hist[i]);
  }
  const float threshold = maxval * kOriPeakRatio;
  int count = 0;
  for (int j = 0; j < n; ++j) {
    const int l = j > 0 ? j - 1 : n - 1;
    const int rr = j < n - 1 ? j + 1 : 0;
    if (hist[j] > hist[l] && hist[j] > hist[rr] && hist[j] >= threshold) {
      float bin = static_cast<float>(j) + 0.5f * (hist[l] - hist[rr]) / (hist[l] - 2 * hist[j] + hist[rr]);
      bin = bin < 0 ? static_cast<float>(n) + bin : bin >= static_cast<float>(n) ? bin - static_cast<float>(n) : bin;
      float angle = bin * (kTwoPi / static_cast<float>(n));
      if (angle >= kTwoPi) angle -= kTwoPi;
      angles[static_cast<std::size_t>(count++)] = angle;
    }
  }
  return count;
}

int descriptor_max_radius(float max_scale) {
  // The radius formula of descriptor_geometry (before its clip to the image diagonal), plus one for rounding.
  const float hist_width = kDescScale * max_scale;
  return static_cast<int>(std::lround(hist_width * std::numbers::sqrt2_v<float> * (kDescWidth + 1) * 0.5f)) + 1;
}

void reserve(DescriptorScratch& scratch, float max_scale) {
  const auto span = static_cast<std::size_t>(2 * descriptor_max_radius(max_scale) + 1);
  scratch.weights_row.reserve(span);
  scratch.weights_col.reserve(span + Plane::kAlign);
  // The SIMD path's samples: 2 rows of 4 (span + lanes), lanes <= kAlign.
  scratch.samples.reserve(Plane::capacity_for(2 * 4 * (span + Plane::kAlign), 2));
}

DescriptorGeometry descriptor_geometry(const Plane& img, float x, float y, float scale, float angle,
                                       DescriptorScratch& scratch) {
  constexpr int d = kDescWidth;
  DescriptorGeometry g;
  const int rows = img.height(), cols = img.width();
  g.px = static_cast<int>(std::lround(x));
  g.py = static_cast<int>(std::lround(y));
  // Sub-pixel offsets are kept (Hess, VLFeat); OpenCV rounds the centre to the pixel.
  g.fx = x - static_cast<float>(g.px);
  g.fy = y - static_cast<float>(g.py);
  const float hist_width = kDescScale * scale;
  g.radius = static_cast<int>(std::lround(hist_width * std::numbers::sqrt2_v<float> * (d + 1) * 0.5f));
  g.radius = std::min(g.radius,
                      static_cast<int>(std::sqrt(static_cast<double>(cols) * cols + static_cast<double>(rows) * rows)));
  g.cos_t = std::cos(angle) / hist_width;
  g.sin_t = std::sin(angle) / hist_width;
  g.angle = angle;
  // exp(-(c_rot^2 + r_rot^2) / (2 (d/2)^2)) with c_rot^2 + r_rot^2 = (di^2 + dj^2) / hist_width^2: separable.
  const float exp_scale = -1.f / (d * d * 0.5f) / (hist_width * hist_width);
  const std::size_t span = static_cast<std::size_t>(2 * g.radius + 1);
  scratch.weights_row.resize(span);
  scratch.weights_col.assign(span + Plane::kAlign, 0.f);  // SIMD reads may run one vector past the window
  for (int i = -g.radius; i <= g.radius; ++i) {
    const float di = static_cast<float>(i) - g.fy, dj = static_cast<float>(i) - g.fx;
    scratch.weights_row[static_cast<std::size_t>(i + g.radius)] = std::exp(di * di * exp_scale);
    scratch.weights_col[static_cast<std::size_t>(i + g.radius)] = std::exp(dj * dj * exp_scale);
  }
  g.i0 = std::max(-g.radius, 1 - g.py);
  g.i1 = std::min(g.radius, rows - 2 - g.py);
  g.j0 = std::max(-g.radius, 1 - g.px);
  g.j1 = std::min(g.radius, cols - 2 - g.px);
  return g;
}

bool descriptor_row_span(const DescriptorGeometry& g, int i, int& j_lo, int& j_hi) {
  // Columns whose rotated position falls inside the (d + 1)-cell square: -d/2 - 0.5 < c_rot, r_rot < d/2 + 0.5.
  constexpr float half = kDescWidth / 2 + 0.5f;
  const float di = static_cast<float>(i) - g.fy;
  float lo = static_cast<float>(g.j0) - g.fx, hi = static_cast<float>(g.j1) - g.fx;  // in dj
  auto clip = [&](float slope, float offset) {
    if (std::abs(slope) < 1e-12f) {
      if (std::abs(offset) >= half) hi = lo - 1;
      return;
    }
    float a = (-half - offset) / slope, b = (half - offset) / slope;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  };
  clip(g.cos_t, -di * g.sin_t);  // c_rot = dj cos - di sin
  clip(g.sin_t, di * g.cos_t);   // r_rot = dj sin + di cos
  if (hi < lo) return false;
  // One column of margin either way: the exact test is done per sample.
  j_lo = std::max(g.j0, static_cast<int>(std::floor(lo + g.fx)) - 1);
  j_hi = std::min(g.j1, static_cast<int>(std::ceil(hi + g.fx)) + 1);
  return j_lo <= j_hi;
}

void descriptor_accumulate_scalar(const Plane& img, const DescriptorGeometry& g, const DescriptorScratch& scratch,
                                  float* hist) {
  constexpr int d = kDescWidth, n = kDescBins;
  const float bins_per_rad = static_cast<float>(n) / kTwoPi;
  for (int i = g.i0; i <= g.i1; ++i) {
    int j_lo = 0, j_hi = 0;
    if (!descriptor_row_span(g, i, j_lo, j_hi)) continue;
    const float di = static_cast<float>(i) - g.fy;
    const float wr = scratch.weights_row[static_cast<std::size_t>(i + g.radius)];
    for (int j = j_lo; j <= j_hi; ++j) {
      const float dj = static_cast<float>(j) - g.fx;
      const float c_rot = dj * g.cos_t - di * g.sin_t;
      const float r_rot = dj * g.sin_t + di * g.cos_t;
      float rbin = r_rot + d / 2 - 0.5f;
      float cbin = c_rot + d / 2 - 0.5f;
      if (!(rbin > -1 && rbin < d && cbin > -1 && cbin < d)) continue;
      float grad = 0, grad_angle = 0;
      gradient_at(img, g.py + i, g.px + j, grad, grad_angle);
      const float m = grad * wr * scratch.weights_col[static_cast<std::size_t>(j + g.radius)];
      float obin = (grad_angle - g.angle) * bins_per_rad;
      const int r0 = static_cast<int>(std::floor(rbin));
      const int c0 = static_cast<int>(std::floor(cbin));
      int o0 = static_cast<int>(std::floor(obin));
      rbin -= static_cast<float>(r0);
      cbin -= static_cast<float>(c0);
      obin -= static_cast<float>(o0);
      if (o0 < 0) o0 += n;
      if (o0 >= n) o0 -= n;
      const float v_r1 = m * rbin, v_r0 = m - v_r1;
      const float v_rc11 = v_r1 * cbin, v_rc10 = v_r1 - v_rc11;
      const float v_rc01 = v_r0 * cbin, v_rc00 = v_r0 - v_rc01;
      const float v_rco111 = v_rc11 * obin, v_rco110 = v_rc11 - v_rco111;
      const float v_rco101 = v_rc10 * obin, v_rco100 = v_rc10 - v_rco101;
      const float v_rco011 = v_rc01 * obin, v_rco010 = v_rc01 - v_rco011;
      const float v_rco001 = v_rc00 * obin, v_rco000 = v_rc00 - v_rco001;
      const int idx = ((r0 + 1) * (d + 2) + c0 + 1) * (n + 2) + o0;
      hist[idx] += v_rco000;
      hist[idx + 1] += v_rco001;
      hist[idx + (n + 2)] += v_rco010;
      hist[idx + (n + 3)] += v_rco011;
      hist[idx + (d + 2) * (n + 2)] += v_rco100;
      hist[idx + (d + 2) * (n + 2) + 1] += v_rco101;
      hist[idx + (d + 3) * (n + 2)] += v_rco110;
      hist[idx + (d + 3) * (n + 2) + 1] += v_rco111;
    }
  }
}

void descriptor_finish(float* hist, std::uint8_t* out) {
  constexpr int d = kDescWidth, n = kDescBins;
  float dst[d * d * n];
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < d; ++j) {
      const int idx = ((i + 1) * (d + 2) + (j + 1)) * (n + 2);
      hist[idx] += hist[idx + n];  // orientation bins are circular
      hist[idx + 1] += hist[idx + n + 1];
      for (int k = 0; k < n; ++k) dst[(i * d + j) * n + k] = hist[idx + k];
    }
  }
  float nrm2 = 0;
  for (float v : dst) nrm2 += v * v;
  const float thr = std::sqrt(nrm2) * kDescMagThreshold;
  nrm2 = 0;
  for (float& v : dst) {
    v = std::min(v, thr);
    nrm2 += v * v;
  }
  const float scale_out = kDescIntFactor / std::max(std::sqrt(nrm2), std::numeric_limits<float>::epsilon());
  for (int k = 0; k < d * d * n; ++k) {
    out[k] = static_cast<std::uint8_t>(std::min(255.f, dst[k] * scale_out + 0.5f));  // >= 0: truncation rounds
  }
}

void descriptor(const Plane& img, float x, float y, float scale, float angle, std::uint8_t* out,
                DescriptorScratch& scratch) {
  const DescriptorGeometry g = descriptor_geometry(img, x, y, scale, angle, scratch);
  float hist[kDescHistLen] = {};
  descriptor_accumulate_scalar(img, g, scratch, hist);
  descriptor_finish(hist, out);
}

}  // namespace rangesift::sift
