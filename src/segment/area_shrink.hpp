#pragma once
// Grey conversion and area down-scaling for the rescaler without per-call heap allocations. cv::cvtColor and
// cv::resize(INTER_AREA) build their coefficient tables in heap buffers on every call (and hand large images to the
// thread pool, which allocates a job); these replicas of OpenCV 4.6's arithmetic give the same pixels (tests compare
// them bit for bit) from tables kept in members, grown only when a larger image than ever before comes in.
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace rangesift::segment {

class AreaShrink {
 public:
  // BGR (CV_8UC3) -> grey (CV_8UC1, same size, caller-allocated): (3735 B + 19235 G + 9798 R + 2^14) >> 15.
  static void bgr_to_grey(const cv::Mat& bgr, cv::Mat& grey);
  // `src` CV_8UC1 -> `dst` CV_8UC1 (caller-allocated, not larger than src on either side): what
  // cv::resize(src, dst, dst.size(), 0, 0, INTER_AREA) gives.
  void shrink(const cv::Mat& src, cv::Mat& dst);
  // Sizes the tables for sources up to `max_src` at once (e.g. the whole colour image), so that a larger segment than
  // any before does not allocate mid-stream.
  void reserve(cv::Size max_src);

 private:
  struct Alpha {
    int di, si;  // destination and source index
    float alpha;
  };
  static int area_table(int ssize, int dsize, double scale, std::vector<Alpha>& tab);
  void shrink_integer(const cv::Mat& src, cv::Mat& dst, int sx, int sy);

  std::vector<Alpha> xtab_, ytab_;
  std::vector<float> buf_, sum_;
};

}  // namespace rangesift::segment
