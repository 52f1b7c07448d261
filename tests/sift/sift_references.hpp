#pragma once
// The reference SIFTs our implementation is measured against (tests and
// benchmarks only, never the product): OpenCV 4.6 cv::SIFT (features2d) and
// VLFeat's vl_sift, plus ours, all returning eval::Points.
#include <opencv2/core.hpp>

#include "sift/sifter.hpp"
#include "sift_eval.hpp"

namespace rangesift::sift::ref {

// Ours with the given options (image BGR or grey). Aborts the test program on
// error (references are test-only).
eval::Points ours(Sifter& sifter, const cv::Mat& image);

// OpenCV cv::SIFT::create() defaults: 3 layers, contrast 0.04, edge 10,
// sigma 1.6, x2 up-sampling.
eval::Points opencv(const cv::Mat& image);

// VLFeat driven as stated in the results: vl_sift_new(w, h, noctaves, 3 levels,
// o_min), peak threshold 0.04 / 3 on the 0..1 scale (OpenCV's), edge threshold
// 10, one descriptor per orientation. noctaves = -1 means all. Descriptors are
// quantised like ours: min(255, 512 v).
eval::Points vlfeat(const cv::Mat& image, int noctaves, int o_min);

// Grey 8-bit copy of a BGR or grey image.
cv::Mat to_grey(const cv::Mat& image);

}  // namespace rangesift::sift::ref
