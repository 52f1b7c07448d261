#include "sift_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace rangesift::sift::eval {
namespace {

cv::Point2f project(const cv::Matx33d& h, cv::Point2f p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

bool inside(cv::Point2f p, cv::Size s) { return p.x >= 0 && p.y >= 0 && p.x <= s.width - 1 && p.y <= s.height - 1; }

// Distinct positions (several orientations share one position).
std::vector<cv::Point2f> distinct(const std::vector<cv::Point2f>& pts) {
  std::vector<cv::Point2f> out = pts;
  std::sort(out.begin(), out.end(),
            [](cv::Point2f a, cv::Point2f b) { return std::tie(a.x, a.y) < std::tie(b.x, b.y); });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

PairScore score_pair(const Points& a, const Points& b, const cv::Matx33d& h, cv::Size size1, cv::Size size2,
                     double tolerance_px, double ratio) {
  PairScore score;
  const cv::Matx33d hinv = h.inv();
  const double tol2 = tolerance_px * tolerance_px;

  // Repeatability: distinct positions visible in both images, greedy one-to-one
  // by distance.
  std::vector<cv::Point2f> pa, pb;
  for (cv::Point2f p : distinct(a.xy)) {
    if (inside(project(h, p), size2)) pa.push_back(project(h, p));
  }
  for (cv::Point2f q : distinct(b.xy)) {
    if (inside(project(hinv, q), size1)) pb.push_back(q);
  }
  score.n1 = static_cast<int>(pa.size());
  score.n2 = static_cast<int>(pb.size());
  std::vector<std::tuple<double, int, int>> close;
  // Sort pb by x for a windowed search.
  std::vector<int> order(pb.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return pb[static_cast<std::size_t>(x)].x < pb[static_cast<std::size_t>(y)].x; });
  std::vector<float> xs(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) xs[i] = pb[static_cast<std::size_t>(order[i])].x;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    auto lo = std::lower_bound(xs.begin(), xs.end(), pa[i].x - static_cast<float>(tolerance_px));
    for (auto it = lo; it != xs.end() && *it <= pa[i].x + static_cast<float>(tolerance_px); ++it) {
      const int j = order[static_cast<std::size_t>(it - xs.begin())];
      const cv::Point2f dv = pa[i] - pb[static_cast<std::size_t>(j)];
      const double d2 = dv.dot(dv);
      if (d2 < tol2) close.emplace_back(d2, static_cast<int>(i), j);
    }
  }
  std::sort(close.begin(), close.end());
  std::vector<char> used_a(pa.size()), used_b(pb.size());
  for (const auto& [d2, i, j] : close) {
    if (used_a[static_cast<std::size_t>(i)] || used_b[static_cast<std::size_t>(j)]) continue;
    used_a[static_cast<std::size_t>(i)] = used_b[static_cast<std::size_t>(j)] = 1;
    ++score.correspondences;
  }
  const int denom = std::min(score.n1, score.n2);
  score.repeatability = denom > 0 ? static_cast<double>(score.correspondences) / denom : 0.0;

  // Matching: nearest / second nearest in image 2 for every image-1 point in
  // the overlap (OpenCV's SIMD batchDistance does the brute force).
  if (b.descriptors.rows >= 2 && a.descriptors.rows > 0) {
    cv::Mat dist, nidx;
    cv::batchDistance(a.descriptors, b.descriptors, dist, CV_32F, nidx, cv::NORM_L2, 2);
    for (int i = 0; i < a.descriptors.rows; ++i) {
      const cv::Point2f pr = project(h, a.xy[static_cast<std::size_t>(i)]);
      if (!inside(pr, size2)) continue;
      const float best = dist.at<float>(i, 0), second = dist.at<float>(i, 1);
      if (!(best < static_cast<float>(ratio) * second)) continue;
      ++score.matches;
      const cv::Point2f dv = pr - b.xy[static_cast<std::size_t>(nidx.at<int>(i, 0))];
      if (dv.dot(dv) < tol2) ++score.correct;
    }
  }
  score.precision = score.matches > 0 ? static_cast<double>(score.correct) / score.matches : 0.0;
  return score;
}

cv::Matx33d read_homography(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open homography " + path);
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) {
    if (!(in >> h.val[i])) throw std::runtime_error("malformed homography " + path);
  }
  return h;
}

cv::Mat to_float_rows(const std::uint8_t* data, int rows, int cols) {
  cv::Mat out(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) out.at<float>(r, c) = data[r * cols + c];
  }
  return out;
}

}  // namespace rangesift::sift::eval
