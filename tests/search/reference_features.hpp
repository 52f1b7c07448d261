#pragma once
// Test/benchmark reference only: OpenCV's SIFT as a source of real descriptors until (and beside) the product SIFT.
// Descriptors are OpenCV's float 0..255 values (x512, clipped) rounded to uint8 - the same scale as ours.
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "sift/features.hpp"

namespace rangesift::testing {

inline sift::Features opencv_sift(const cv::Mat& gray, int max_features = 0) {
  auto sift = cv::SIFT::create(max_features);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  sift->detectAndCompute(gray, cv::noArray(), kps, desc);
  sift::Features f;
  for (int i = 0; i < desc.rows; ++i) {
    const cv::KeyPoint& k = kps[static_cast<std::size_t>(i)];
    f.keypoints.push_back({k.pt.x, k.pt.y, k.size / 2.f, k.angle * float(CV_PI / 180.0), k.response, 0, 0});
    for (int j = 0; j < 128; ++j) f.descriptors.push_back(cv::saturate_cast<std::uint8_t>(desc.at<float>(i, j)));
  }
  return f;
}

inline cv::Mat load_gray(const std::string& path) { return cv::imread(path, cv::IMREAD_GRAYSCALE); }

}  // namespace rangesift::testing
