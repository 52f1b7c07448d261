#include "sift_references.hpp"

#include <cstdio>
#include <cstdlib>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

extern "C" {
#include <vl/sift.h>
}

namespace rangesift::sift::ref {

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

eval::Points ours(Sifter& sifter, const cv::Mat& image) {
  Features f;
  if (auto ok = sifter.process(image, f); !ok) {
    std::fprintf(stderr, "ours: %s\n", ok.error().message().c_str());
    std::abort();
  }
  eval::Points p;
  for (const Keypoint& k : f.keypoints) p.xy.emplace_back(k.x, k.y);
  p.descriptors = eval::to_float_rows(f.descriptors.data(), static_cast<int>(f.size()), kDescriptorBytes);
  return p;
}

eval::Points opencv(const cv::Mat& image) {
  auto sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> kps;
  eval::Points p;
  sift->detectAndCompute(image, cv::noArray(), kps, p.descriptors);
  for (const auto& k : kps) p.xy.push_back(k.pt);
  return p;
}

eval::Points vlfeat(const cv::Mat& image, int noctaves, int o_min) {
  cv::Mat grey = to_grey(image), f32;
  grey.convertTo(f32, CV_32F, 1.0 / 255.0);
  VlSiftFilt* filt = vl_sift_new(f32.cols, f32.rows, noctaves, 3, o_min);
  vl_sift_set_peak_thresh(filt, 0.04 / 3);
  vl_sift_set_edge_thresh(filt, 10);
  eval::Points p;
  std::vector<float> rows;
  float desc[128];
  if (vl_sift_process_first_octave(filt, f32.ptr<float>(0)) == VL_ERR_OK) {
    do {
      vl_sift_detect(filt);
      const VlSiftKeypoint* keys = vl_sift_get_keypoints(filt);
      const int n = vl_sift_get_nkeypoints(filt);
      for (int i = 0; i < n; ++i) {
        double angles[4];
        const int na = vl_sift_calc_keypoint_orientations(filt, angles, &keys[i]);
        for (int a = 0; a < na; ++a) {
          vl_sift_calc_keypoint_descriptor(filt, desc, &keys[i], angles[a]);
          p.xy.emplace_back(keys[i].x, keys[i].y);
          for (float v : desc) rows.push_back(std::min(255.f, static_cast<float>(static_cast<int>(512.f * v))));
        }
      }
    } while (vl_sift_process_next_octave(filt) == VL_ERR_OK);
  }
  vl_sift_delete(filt);
  p.descriptors = cv::Mat(static_cast<int>(p.xy.size()), 128, CV_32F);
  if (!rows.empty()) std::copy(rows.begin(), rows.end(), p.descriptors.ptr<float>(0));
  return p;
}

}  // namespace rangesift::sift::ref
