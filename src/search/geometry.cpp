#include "search/geometry.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace rangesift::search {
namespace {

std::uint64_t next(std::uint64_t& s) noexcept {  // xorshift64*
  s ^= s >> 12;
  s ^= s << 25;
  s ^= s >> 27;
  return s * 0x2545F4914F6CDD1DULL;
}

// DLT with h33 = 1 from exactly 4 correspondences; false if they are (nearly) degenerate.
bool solve_homography(const PointMatch* m[4], Eigen::Matrix3d& h) {
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double x = m[i]->qx, y = m[i]->qy, u = m[i]->rx, v = m[i]->ry;
    a.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    a.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  if (lu.rank() < 8) return false;
  const Eigen::Matrix<double, 8, 1> p = lu.solve(b);
  h << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), 1.0;
  // Reject flips and extreme distortions: a real view of a planar object keeps orientation.
  const double det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  return std::isfinite(det) && det > 1e-4 && det < 1e4;
}

std::uint32_t count_inliers(std::span<const PointMatch> matches, const Eigen::Matrix3d& h, double thr2) {
  std::uint32_t n = 0;
  for (const PointMatch& m : matches) {
    const double w = h(2, 0) * m.qx + h(2, 1) * m.qy + h(2, 2);
    if (w <= 1e-9) continue;
    const double u = (h(0, 0) * m.qx + h(0, 1) * m.qy + h(0, 2)) / w - m.rx;
    const double v = (h(1, 0) * m.qx + h(1, 1) * m.qy + h(1, 2)) / w - m.ry;
    n += (u * u + v * v) <= thr2;
  }
  return n;
}

// Least-squares refit (h33 = 1) on every inlier of `h`: normal equations of the 2m x 8 system, no allocation.
bool refit(std::span<const PointMatch> matches, const Eigen::Matrix3d& h, double thr2, Eigen::Matrix3d& out) {
  Eigen::Matrix<double, 8, 8> ata = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> atb = Eigen::Matrix<double, 8, 1>::Zero();
  std::uint32_t used = 0;
  for (const PointMatch& m : matches) {
    const double w = h(2, 0) * m.qx + h(2, 1) * m.qy + h(2, 2);
    if (w <= 1e-9) continue;
    const double eu = (h(0, 0) * m.qx + h(0, 1) * m.qy + h(0, 2)) / w - m.rx;
    const double ev = (h(1, 0) * m.qx + h(1, 1) * m.qy + h(1, 2)) / w - m.ry;
    if (eu * eu + ev * ev > thr2) continue;
    const double x = m.qx, y = m.qy, u = m.rx, v = m.ry;
    Eigen::Matrix<double, 8, 1> r1, r2;
    r1 << x, y, 1, 0, 0, 0, -u * x, -u * y;
    r2 << 0, 0, 0, x, y, 1, -v * x, -v * y;
    ata += r1 * r1.transpose() + r2 * r2.transpose();
    atb += r1 * u + r2 * v;
    ++used;
  }
  if (used < 5) return false;
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 8, 1> p = ldlt.solve(atb);
  if (!p.allFinite()) return false;
  out << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), 1.0;
  return true;
}

}  // namespace

std::uint32_t homography_inliers(std::span<const PointMatch> matches, const GeometryOptions& options) {
  const std::size_t n = matches.size();
  if (n < 4) return 0;
  const double thr2 = double{options.threshold_px} * options.threshold_px;
  std::uint64_t state = options.seed | 1;
  std::uint32_t best = 0;
  std::uint32_t iterations = options.max_iterations;
  for (std::uint32_t it = 0; it < iterations; ++it) {
    std::size_t pick[4];
    for (int i = 0; i < 4; ++i) {
      bool fresh;
      do {
        pick[i] = next(state) % n;
        fresh = true;
        for (int j = 0; j < i; ++j) fresh &= pick[j] != pick[i];
      } while (!fresh);
    }
    const PointMatch* sample[4] = {&matches[pick[0]], &matches[pick[1]], &matches[pick[2]], &matches[pick[3]]};
    Eigen::Matrix3d h;
    if (!solve_homography(sample, h)) continue;
    std::uint32_t inliers = count_inliers(matches, h, thr2);
    // Local optimisation: a minimal sample from noisy points fits its own 4 points best; a refit on all its
    // inliers recovers the rest.
    for (int lo = 0; lo < 3 && inliers >= 8; ++lo) {
      Eigen::Matrix3d refined;
      if (!refit(matches, h, thr2, refined)) break;
      const std::uint32_t more = count_inliers(matches, refined, thr2);
      if (more <= inliers) break;
      inliers = more;
      h = refined;
    }
    if (inliers > best) {
      best = inliers;
      // Adaptive stop: enough iterations for a 99 % chance of one all-inlier sample at this inlier rate.
      const double w = double(best) / double(n);
      const double p_all = w * w * w * w;
      if (p_all > 1e-9) {
        const double need = std::log(0.01) / std::log(std::max(1e-12, 1.0 - p_all));
        iterations = std::min<std::uint32_t>(options.max_iterations, static_cast<std::uint32_t>(need) + 1);
      }
    }
  }
  return best;
}

}  // namespace rangesift::search
