#include "daemon/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

namespace rangesift::daemon {
namespace {

constexpr std::size_t kTable = 1 << 16;  // noise tables: 64 Ki entries, indexed with a per-frame offset

std::uint32_t hash(std::uint32_t x) noexcept {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

}  // namespace

Intrinsics Intrinsics::from_hfov(int width, int height, double hfov_deg) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_deg * std::numbers::pi / 180.0);
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

Result<cv::Mat> read_ppm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::not_found, path + ": cannot open the photograph", errno);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  in >> magic;
  // Skip comments between header fields.
  auto next_int = [&in](int& v) {
    while (in >> std::ws && in.peek() == '#') in.ignore(1 << 20, '\n');
    in >> v;
  };
  next_int(w);
  next_int(h);
  next_int(maxval);
  if (magic != "P6" || !in || w <= 0 || h <= 0 || w > 16384 || h > 16384 || maxval != 255) {
    return fail(Errc::bad_input, path + ": not a binary 8-bit PPM (P6, maxval 255)");
  }
  in.get();  // the single whitespace after maxval
  cv::Mat rgb(h, w, CV_8UC3);
  in.read(reinterpret_cast<char*>(rgb.data), static_cast<std::streamsize>(rgb.total() * 3));
  if (!in) return fail(Errc::bad_input, path + ": truncated PPM pixel data");
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

Result<std::shared_ptr<const Scene>> Scene::load(const config::SceneSection& section, Nanos t0_ns) {
  std::shared_ptr<Scene> s(new Scene());
  s->wall_mm_ = section.wall_mm;
  s->t0_ns_ = t0_ns;
  for (const auto& obj : section.objects) {
    auto img = read_ppm(obj.image);
    if (!img) return std::unexpected(img.error().context("scene.object \"" + obj.name + "\""));
    Poster p;
    p.name = obj.name;
    p.spec = obj;
    p.width_mm = obj.width_mm;
    p.height_mm = obj.width_mm * img->rows / img->cols;
    p.mips.push_back(*img);
    while (p.mips.back().cols >= 16 && p.mips.back().rows >= 16) {
      cv::Mat half;
      cv::pyrDown(p.mips.back(), half);
      p.mips.push_back(half);
    }
    s->posters_.push_back(std::move(p));
  }
  std::mt19937 rng(section.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  s->gauss_.resize(kTable);
  s->uniform_.resize(kTable);
  for (std::size_t i = 0; i < kTable; ++i) {
    s->gauss_[i] = gauss(rng);
    s->uniform_[i] = uni(rng);
  }
  return std::shared_ptr<const Scene>(std::move(s));
}

double Scene::distance_mm(std::size_t i, Nanos t) const noexcept {
  const auto& o = posters_[i].spec;
  if (o.period_s <= 0) return o.near_mm;
  const double cycles = static_cast<double>(t - t0_ns_) * 1e-9 / o.period_s + o.phase;
  const double a = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * cycles);  // 0 at near, 1 at far, smooth
  return o.near_mm + a * (o.far_mm - o.near_mm);
}

cv::Rect2d Scene::rect(std::size_t i, Nanos t, const Intrinsics& k) const noexcept {
  const auto& p = posters_[i];
  const double z = distance_mm(i, t);
  // The poster centre lies on a fixed ray of the view, so it keeps its place in the image while it moves in depth.
  const double u = k.cx + p.spec.x * k.cx;
  const double v = k.cy + p.spec.y * k.cy;
  const double w = k.fx * p.width_mm / z;
  const double h = k.fy * p.height_mm / z;
  return {u - 0.5 * w, v - 0.5 * h, w, h};
}

void Scene::render_colour(Nanos t, const Intrinsics& k, double noise_amplitude, std::uint32_t noise_seed,
                          cv::Mat& out) const {
  // The wall: a smooth low-contrast gradient, nothing SIFT would latch on to.
  for (int y = 0; y < k.height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    const int base = 120 + 20 * y / k.height;
    for (int x = 0; x < k.width; ++x) {
      const int g = base + 10 * x / k.width;
      row[3 * x + 0] = static_cast<std::uint8_t>(g);
      row[3 * x + 1] = static_cast<std::uint8_t>(g + 4);
      row[3 * x + 2] = static_cast<std::uint8_t>(g + 8);
    }
  }
  // Far to near (painter's order), so a near poster hides a far one.
  std::size_t order[64];
  const std::size_t n = std::min<std::size_t>(posters_.size(), 64);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order, order + n, [&](std::size_t a, std::size_t b) { return distance_mm(a, t) > distance_mm(b, t); });
  for (std::size_t oi = 0; oi < n; ++oi) {
    const std::size_t i = order[oi];
    const cv::Rect2d r = rect(i, t, k);
    const auto& mips = posters_[i].mips;
    // Mip level with texture pixels per screen pixel in [1, 2): bilinear from there does not alias.
    std::size_t level = 0;
    while (level + 1 < mips.size() && mips[level + 1].cols >= r.width) ++level;
    const cv::Mat& tex = mips[level];
    const double sx = tex.cols / r.width, sy = tex.rows / r.height;
    const int x0 = std::max(0, static_cast<int>(std::ceil(r.x - 0.5)));
    const int x1 = std::min(k.width, static_cast<int>(std::ceil(r.x + r.width - 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(r.y - 0.5)));
    const int y1 = std::min(k.height, static_cast<int>(std::ceil(r.y + r.height - 0.5)));
    for (int y = y0; y < y1; ++y) {
      const double ty = std::clamp((y + 0.5 - r.y) * sy - 0.5, 0.0, tex.rows - 1.001);
      const int iy = static_cast<int>(ty);
      const float fy = static_cast<float>(ty - iy);
      const auto* t0 = tex.ptr<std::uint8_t>(iy);
      const auto* t1 = tex.ptr<std::uint8_t>(std::min(iy + 1, tex.rows - 1));
      auto* row = out.ptr<std::uint8_t>(y);
      for (int x = x0; x < x1; ++x) {
        const double tx = std::clamp((x + 0.5 - r.x) * sx - 0.5, 0.0, tex.cols - 1.001);
        const int ix = static_cast<int>(tx);
        const float fx = static_cast<float>(tx - ix);
        const int jx = std::min(ix + 1, tex.cols - 1);
        for (int c = 0; c < 3; ++c) {
          const float top = t0[3 * ix + c] + fx * (t0[3 * jx + c] - t0[3 * ix + c]);
          const float bottom = t1[3 * ix + c] + fx * (t1[3 * jx + c] - t1[3 * ix + c]);
          row[3 * x + c] = static_cast<std::uint8_t>(top + fy * (bottom - top) + 0.5f);
        }
      }
    }
  }
  if (noise_amplitude > 0) {
    const std::size_t mask = kTable - 1;
    std::size_t idx = hash(noise_seed) & mask;
    const auto amp = static_cast<float>(noise_amplitude);
    for (int y = 0; y < k.height; ++y) {
      auto* row = out.ptr<std::uint8_t>(y);
      idx = (idx + hash(noise_seed + static_cast<std::uint32_t>(y))) & mask;  // rows decorrelated
      for (int x = 0; x < 3 * k.width; ++x) {
        const float v = row[x] + amp * gauss_[(idx + static_cast<std::size_t>(x)) & mask];
        row[x] = static_cast<std::uint8_t>(std::clamp(v, 0.f, 255.f));
      }
    }
  }
}

void Scene::render_range(Nanos t, const Intrinsics& k, const RangeRender& rr, std::uint32_t noise_seed,
                         cv::Mat& out) const {
  // Depth per pixel: the wall, then posters far to near.
  std::size_t order[64];
  const std::size_t n = std::min<std::size_t>(posters_.size(), 64);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order, order + n, [&](std::size_t a, std::size_t b) { return distance_mm(a, t) > distance_mm(b, t); });
  const std::size_t mask = kTable - 1;
  std::size_t idx = hash(noise_seed) & mask;
  const float max_counts = std::min(65534.f, static_cast<float>(rr.max_range_mm / rr.unit_mm));
  for (int y = 0; y < k.height; ++y) {
    auto* row = out.ptr<std::uint16_t>(y);
    const auto wall = static_cast<std::uint16_t>(std::min(wall_mm_ / rr.unit_mm, 65535.0));
    for (int x = 0; x < k.width; ++x) row[x] = wall;
  }
  for (std::size_t oi = 0; oi < n; ++oi) {
    const std::size_t i = order[oi];
    const cv::Rect2d r = rect(i, t, k);
    const auto z = static_cast<std::uint16_t>(std::min(distance_mm(i, t) / rr.unit_mm, 65535.0));
    const int x0 = std::max(0, static_cast<int>(std::ceil(r.x - 0.5)));
    const int x1 = std::min(k.width, static_cast<int>(std::ceil(r.x + r.width - 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(r.y - 0.5)));
    const int y1 = std::min(k.height, static_cast<int>(std::ceil(r.y + r.height - 0.5)));
    for (int y = y0; y < y1; ++y) {
      auto* row = out.ptr<std::uint16_t>(y);
      for (int x = x0; x < x1; ++x) row[x] = z;
    }
  }
  // ToF-like errors: Gaussian noise proportional to range, dropouts (0), saturation beyond the maximum range.
  const auto noise = static_cast<float>(rr.noise_fraction);
  const auto dropout = static_cast<float>(rr.dropout_fraction);
  for (int y = 0; y < k.height; ++y) {
    auto* row = out.ptr<std::uint16_t>(y);
    idx = (idx + hash(noise_seed ^ static_cast<std::uint32_t>(y * 2654435761u))) & mask;
    for (int x = 0; x < k.width; ++x) {
      const std::size_t j = (idx + static_cast<std::size_t>(x)) & mask;
      if (uniform_[j] < dropout) {
        row[x] = 0;
        continue;
      }
      const float counts = row[x] * (1.f + noise * gauss_[(j * 7 + 13) & mask]);
      row[x] = counts > max_counts ? rr.invalid_high : static_cast<std::uint16_t>(std::max(1.f, counts + 0.5f));
    }
  }
}

int Scene::ground_truth(Nanos t, const Intrinsics& colour, const cv::Rect& box) const noexcept {
  const double box_area = std::max(1.0, static_cast<double>(box.area()));
  int best = -1;
  double best_overlap = 0;
  for (std::size_t i = 0; i < posters_.size(); ++i) {
    const cv::Rect2d r = rect(i, t, colour) & cv::Rect2d(box.x, box.y, box.width, box.height);
    const double overlap = r.area() / box_area;
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best = static_cast<int>(i);
    }
  }
  return best_overlap >= 0.5 ? best : -1;
}

}  // namespace rangesift::daemon
