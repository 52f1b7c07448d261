#pragma once
// Our own SIFT (Lowe 2004, OpenCV/Hess conventions where Lowe leaves a choice)
// with octave control: a plain stage, process(image) -> Features, reusing its
// buffers so a warm call for the same image size allocates nothing.
#include <memory>
#include <opencv2/core.hpp>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "sift/features.hpp"

namespace rangesift::sift {

struct SiftOptions {
  int first_octave = -1;            // -1: up-sample x2 first (as OpenCV); 0: native; k >
                                    // 0: start at 1/2^k
  int octaves = 0;                  // 0 = all (until the octave is smaller than the detection
                                    // border allows)
  int intervals = 3;                // S: S+3 Gaussian and S+2 DoG images per octave
  float sigma = 1.6f;               // sigma0 of each octave's first image
  float contrast_threshold = 0.04f; /* OpenCV convention, divided by intervals */
  float edge_threshold = 10.f;      // principal-curvature ratio r
  int max_keypoints = 0;            /* 0 = unlimited, strongest first */
  int threads = 1;                  // 1 = the calling thread only; n > 1 = a fixed pool of n-1 workers
  // Additions to the fixed contract:
  bool scalar_reference = false;  // run the scalar reference kernels instead of SIMD (tests)
};

// Checks ranges; the message names the field and the value.
Status validate(const SiftOptions& options);

class Sifter {
 public:
  explicit Sifter(SiftOptions options = {});
  ~Sifter();
  Sifter(Sifter&&) noexcept;
  Sifter& operator=(Sifter&&) noexcept;
  Sifter(const Sifter&) = delete;
  Sifter& operator=(const Sifter&) = delete;

  // image: CV_8UC1 or CV_8UC3 (BGR), at least 16x16. mask (optional): CV_8UC1
  // of the same size; keypoints where it is 0 are dropped. `out` is cleared and
  // refilled (its capacity is kept).
  Status process(const cv::Mat& image, Features& out, const cv::Mat& mask = cv::Mat());

  [[nodiscard]] const SiftOptions& options() const;
  Status set_options(const SiftOptions& options);

  // Timing split of the last call (monotonic ns).
  struct Timing {
    Nanos scale_space = 0;  // grey/float conversion, up-sampling, Gaussian and DoG images
    Nanos detection = 0;    // extrema, sub-pixel refinement, contrast and edge tests
    Nanos orientation = 0;  // gradient images and orientation histograms
    Nanos descriptors = 0;
  };
  [[nodiscard]] const Timing& last_timing() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::sift
