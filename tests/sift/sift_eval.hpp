#pragma once
// Detector/descriptor evaluation on an image pair with a known homography
// (Oxford protocol, simplified): repeatability (3 px, one-to-one, overlap
// region) and ratio-test (0.8) matching precision. Shared by the quality tests
// and bench/sift/sift_quality so both compute the same figures for ours, OpenCV
// and VLFeat.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rangesift::sift::eval {

struct Points {
  std::vector<cv::Point2f> xy;
  cv::Mat descriptors;  // CV_32F, one row per point (any scale: ratio test and
                        // L2 are scale-free)
};

struct PairScore {
  double repeatability = 0;
  double precision = 0;
  int correspondences = 0;  // one-to-one position matches within the pixel tolerance
  int matches = 0;          // ratio-test matches of points in the overlap region
  int correct = 0;          // ... whose partner is within the tolerance of the projection
  int n1 = 0, n2 = 0;       // distinct positions in the overlap region
};

// H maps image-1 pixel coordinates to image 2.
PairScore score_pair(const Points& a, const Points& b, const cv::Matx33d& h, cv::Size size1, cv::Size size2,
                     double tolerance_px = 3.0, double ratio = 0.8);

// Oxford text homography file (3 rows of 3 numbers).
cv::Matx33d read_homography(const std::string& path);

// Descriptors in uint8 rows -> CV_32F matrix.
cv::Mat to_float_rows(const std::uint8_t* data, int rows, int cols);

}  // namespace rangesift::sift::eval
