// Quality table: our SIFT beside OpenCV 4.6 and VLFeat on Oxford affine pairs (repeatability at 3 px, one-to-one,
// overlap region; ratio-test 0.8 precision at 3 px), computed by the same code as tests/sift/quality_test.cpp.
// Writes markdown to stdout or --out FILE.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "sift_references.hpp"

namespace {

using namespace rangesift::sift;

std::string cell(const eval::PairScore& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f / %.3f (%d, %d)", s.repeatability, s.precision, s.n1, s.matches);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path;
  bool smoke = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      out_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--smoke")) {
      smoke = true;
    } else {
      std::fprintf(stderr, "usage: sift_quality [--out FILE.md] [--smoke]\n");
      return 2;
    }
  }
  const std::string root = std::string(RANGESIFT_DATA_DIR) + "/oxford_affine/";
  struct Pair {
    const char* set;
    int to;
  };
  std::vector<Pair> pairs = {{"graf", 2}, {"graf", 3}, {"boat", 2}, {"bikes", 2}, {"leuven", 2},
                             {"ubc", 2},  {"bark", 2}, {"wall", 2}, {"trees", 2}};
  if (smoke) pairs = {{"graf", 2}};
  std::string md;
  md +=
      "Each cell: repeatability / ratio-test precision (distinct positions in the overlap of image 1, ratio-test "
      "matches). Repeatability: 3 px, one-to-one, overlap region; precision: ratio 0.8, correct within 3 px of "
      "the homography. OpenCV: cv::SIFT::create() defaults. VLFeat: vl_sift_new(w, h, noctaves, 3, o_min), peak "
      "threshold 0.04/3 (0..1 image), edge 10, one descriptor per orientation.\n\n";
  md +=
      "| pair | ours full | OpenCV 4.6 full | VLFeat all octaves o_min -1 | ours single octave | VLFeat single octave "
      "(noctaves 1, o_min 0) |\n| --- | --- | --- | --- | --- | --- |\n";
  SiftOptions one;
  one.first_octave = 0;
  one.octaves = 1;
  Sifter full, single(one);
  for (const Pair& p : pairs) {
    const cv::Mat a = cv::imread(root + p.set + "/img1.png", cv::IMREAD_COLOR);
    const cv::Mat b = cv::imread(root + p.set + "/img" + std::to_string(p.to) + ".png", cv::IMREAD_COLOR);
    if (a.empty() || b.empty()) {
      std::fprintf(stderr, "sift_quality: cannot read %s images under %s\n", p.set, root.c_str());
      return 1;
    }
    const cv::Matx33d h = eval::read_homography(root + p.set + "/H1to" + std::to_string(p.to) + "p");
    auto score = [&](const eval::Points& pa, const eval::Points& pb) {
      return eval::score_pair(pa, pb, h, a.size(), b.size());
    };
    md += std::string("| ") + p.set + " 1→" + std::to_string(p.to) + " | " +
          cell(score(ref::ours(full, a), ref::ours(full, b))) + " | " + cell(score(ref::opencv(a), ref::opencv(b))) +
          " | " + cell(score(ref::vlfeat(a, -1, -1), ref::vlfeat(b, -1, -1))) + " | " +
          cell(score(ref::ours(single, a), ref::ours(single, b))) + " | " +
          cell(score(ref::vlfeat(a, 1, 0), ref::vlfeat(b, 1, 0))) + " |\n";
    std::fprintf(stderr, "%s 1->%d done\n", p.set, p.to);
  }
  // The rescaling claim: boat 1->3, image 1 down-scaled by the zoom at the image centre.
  if (!smoke) {
    const cv::Mat a = cv::imread(root + "boat/img1.png", cv::IMREAD_COLOR);
    const cv::Mat b = cv::imread(root + "boat/img3.png", cv::IMREAD_COLOR);
    const cv::Matx33d h = eval::read_homography(root + "boat/H1to3p");
    auto proj = [&](double x, double y) {
      const cv::Vec3d q = h * cv::Vec3d(x, y, 1);
      return cv::Vec2d(q[0] / q[2], q[1] / q[2]);
    };
    const double cx = a.cols / 2.0, cy = a.rows / 2.0;
    const cv::Vec2d dx = (proj(cx + 1, cy) - proj(cx - 1, cy)) / 2, dy = (proj(cx, cy + 1) - proj(cx, cy - 1)) / 2;
    const double zoom = std::sqrt(std::abs(dx[0] * dy[1] - dx[1] * dy[0]));
    cv::Mat small;
    cv::resize(a, small, cv::Size(), zoom, zoom, cv::INTER_AREA);
    const cv::Matx33d h_small = h * cv::Matx33d(1 / zoom, 0, 0, 0, 1 / zoom, 0, 0, 0, 1);
    const auto pb = ref::ours(single, b);
    const auto raw = eval::score_pair(ref::ours(single, a), pb, h, a.size(), b.size());
    const auto scaled = eval::score_pair(ref::ours(single, small), pb, h_small, small.size(), b.size());
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "\nRescaling claim (ours, single octave), boat 1→3, zoom %.3f at the centre: raw pair %s, correct "
                  "matches %d; image 1 pre-scaled by the zoom %s, correct matches %d.\n",
                  zoom, cell(raw).c_str(), raw.correct, cell(scaled).c_str(), scaled.correct);
    md += buf;
  }
  if (out_path.empty()) {
    std::fputs(md.c_str(), stdout);
  } else {
    std::FILE* f = std::fopen(out_path.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "sift_quality: --out %s: cannot create\n", out_path.c_str());
      return 1;
    }
    std::fputs(md.c_str(), f);
    std::fclose(f);
  }
  return 0;
}
