#include "sift/keypoint_ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rangesift::sift {
namespace {

constexpr int kMaxInterpSteps = 5;
constexpr float kOriSigmaFactor = 1.5f;  // orientation window: Gaussian of 1.5 sigma
constexpr float kOriRadiusFactor = 3.f * kOriSigmaFactor;
constexpr float kOriPeakRatio = 0.8f;
constexpr int kDescWidth = 4;      // d: 4x4 spatial cells
constexpr int kDescBins = 8;       // n: orientation bins per cell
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
  int step = 0;
  for (; step < kMaxInterpSteps; ++step) {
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
    // At an open end of the scale range the scale offset cannot be followed: only x and y must converge.
    const bool pinned =
        (xi <= -0.5f && layer == 1 && params.open_below) || (xi >= 0.5f && layer == intervals && params.open_above);
    if ((std::abs(xi) < 0.5f || pinned) && std::abs(xr) < 0.5f && std::abs(xc) < 0.5f) break;
    constexpr float kHuge = static_cast<float>(std::numeric_limits<int>::max() / 3);
    if (std::abs(xi) > kHuge || std::abs(xr) > kHuge || std::abs(xc) > kHuge) return false;
    c += static_cast<int>(std::lround(xc));
    r += static_cast<int>(std::lround(xr));
    if (!pinned) layer += static_cast<int>(std::lround(xi));
    if (layer < 1 || layer > intervals || c < kImageBorder || c >= cols - kImageBorder || r < kImageBorder ||
        r >= rows - kImageBorder) {
      return false;
    }
  }
  if (step >= kMaxInterpSteps) return false;

  const Plane& img = dog[static_cast<std::size_t>(layer)];
  const Plane& prev = dog[static_cast<std::size_t>(layer - 1)];
  const Plane& next = dog[static_cast<std::size_t>(layer + 1)];
  grad[0] = (img.at(r, c + 1) - img.at(r, c - 1)) * deriv_scale;
  grad[1] = (img.at(r + 1, c) - img.at(r - 1, c)) * deriv_scale;
  grad[2] = (next.at(r, c) - prev.at(r, c)) * deriv_scale;
  if (std::abs(xi) >= 1.5f) return false;  // only reachable at an open end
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

int orientations(const Plane& mag, const Plane& ori, int r, int c, float scale,
                 std::array<float, kOrientationBins>& angles) {
  constexpr int n = kOrientationBins;
  const int radius = static_cast<int>(std::lround(kOriRadiusFactor * scale));
  const float sigma = kOriSigmaFactor * scale;
  const float exp_scale = -1.f / (2.f * sigma * sigma);
  const int rows = mag.height(), cols = mag.width();
  // Gaussian weight exp(-(i^2+j^2)/2s^2) is separable: one table serves rows
  // and columns.
  float wtab[64 * 2 + 1];
  const int rad = std::min(radius, 64);
  for (int i = -rad; i <= rad; ++i) wtab[i + rad] = std::exp(static_cast<float>(i * i) * exp_scale);

  float raw[n + 4] = {};
  float* temp = raw + 2;
  const float bins_per_rad = static_cast<float>(n) / kTwoPi;
  const int y0 = std::max(r - rad, 1), y1 = std::min(r + rad, rows - 2);
  const int x0 = std::max(c - rad, 1), x1 = std::min(c + rad, cols - 2);
  for (int y = y0; y <= y1; ++y) {
    const float* m = mag.row(y);
    const float* o = ori.row(y);
    const float wy = wtab[y - r + rad];
    for (int x = x0; x <= x1; ++x) {
      int bin = static_cast<int>(std::lround(bins_per_rad * o[x]));
      if (bin >= n) bin -= n;
      temp[bin] += wy * wtab[x - c + rad] * m[x];
    }
  }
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

void descriptor(const Plane& mag, const Plane& ori, float x, float y, float scale, float angle, std::uint8_t* out,
                DescriptorScratch& scratch) {
  constexpr int d = kDescWidth, n = kDescBins;
  const int rows = mag.height(), cols = mag.width();
  const int px = static_cast<int>(std::lround(x)), py = static_cast<int>(std::lround(y));
  const float fx = x - static_cast<float>(px), fy = y - static_cast<float>(py);
  const float hist_width = kDescScale * scale;
  int radius = static_cast<int>(std::lround(hist_width * std::numbers::sqrt2_v<float> * (d + 1) * 0.5f));
  radius = std::min(radius,
                    static_cast<int>(std::sqrt(static_cast<double>(cols) * cols + static_cast<double>(rows) * rows)));
  const float cos_t = std::cos(angle) / hist_width;
  const float sin_t = std::sin(angle) / hist_width;
  const float bins_per_rad = static_cast<float>(n) / kTwoPi;
  // exp(-(c_rot^2 + r_rot^2) / (2 (d/2)^2)) with c_rot^2 + r_rot^2 = (di^2 +
  // dj^2) / hist_width^2: separable.
  const float exp_scale = -1.f / (d * d * 0.5f) / (hist_width * hist_width);
  const std::size_t span = static_cast<std::size_t>(2 * radius + 1);
  scratch.weights_row.resize(span);
  scratch.weights_col.resize(span);
  for (int i = -radius; i <= radius; ++i) {
    const float di = static_cast<float>(i) - fy, dj = static_cast<float>(i) - fx;
    scratch.weights_row[static_cast<std::size_t>(i + radius)] = std::exp(di * di * exp_scale);
    scratch.weights_col[static_cast<std::size_t>(i + radius)] = std::exp(dj * dj * exp_scale);
  }

  constexpr int hist_len = (d + 2) * (d + 2) * (n + 2);
  float hist[hist_len] = {};
  const int i0 = std::max(-radius, 1 - py), i1 = std::min(radius, rows - 2 - py);
  const int j0 = std::max(-radius, 1 - px), j1 = std::min(radius, cols - 2 - px);
  for (int i = i0; i <= i1; ++i) {
    const float di = static_cast<float>(i) - fy;
    const float* mrow = mag.row(py + i) + px;
    const float* orow = ori.row(py + i) + px;
    const float wr = scratch.weights_row[static_cast<std::size_t>(i + radius)];
    for (int j = j0; j <= j1; ++j) {
      const float dj = static_cast<float>(j) - fx;
      const float c_rot = dj * cos_t - di * sin_t;
      const float r_rot = dj * sin_t + di * cos_t;
      float rbin = r_rot + d / 2 - 0.5f;
      float cbin = c_rot + d / 2 - 0.5f;
      if (!(rbin > -1 && rbin < d && cbin > -1 && cbin < d)) continue;
      const float m = mrow[j] * wr * scratch.weights_col[static_cast<std::size_t>(j + radius)];
      float obin = (orow[j] - angle) * bins_per_rad;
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
    out[k] = static_cast<std::uint8_t>(std::min(255.f, std::round(dst[k] * scale_out)));
  }
}

}  // namespace rangesift::sift
