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
  bool whole_planes = false;  // keep every scale-space image whole, not as row rings (tests: same output, more memory)
};

// The largest job a Sifter must run without allocating (Sifter::reserve).
struct SiftCapacity {
  int max_width = 0;           // input image width bound, pixels
  int max_height = 0;          // input image height bound, pixels
  std::size_t max_pixels = 0;  // input area bound; 0 = max_width * max_height
  // Keypoints before the max_keypoints selection (extrema that pass refinement); 0 = one per
  // kPixelsPerCandidate input pixels.
  std::size_t max_candidates = 0;
};
// The default candidate bound: real images give one keypoint per ~85-370 input pixels (graf at 320x240 to
// 1296x964, x2 up-sampled first octave, bench/results/sift.md); one per 16 leaves a wide margin and costs ~13 bytes
// per input pixel.
inline constexpr std::size_t kPixelsPerCandidate = 16;

// Images smaller than this on either side are refused by process(). A caller on a per-frame path checks
// large_enough() first: the refusal's message is a heap string.
inline constexpr int kMinImageSide = 16;
[[nodiscard]] constexpr bool large_enough(int width, int height) noexcept {
  return width >= kMinImageSide && height >= kMinImageSide;
}

// Checks ranges; the message names the field and the value.
Status validate(const SiftOptions& options);

// Output conventions (Keypoint in features.hpp):
// - x, y: input-image pixels, pixel centres at integers. The x2 up-sampling uses aligned pixel centres (up-sampled
//   pixel X is input X / 2 - 0.25), and the coordinates are corrected for it (OpenCV leaves a 0.25 px bias).
// - sigma: Lowe's/OpenCV's scale (OpenCV KeyPoint::size / 2): the lower sigma of the DoG pair, so a Gaussian blob of
//   sigma b is reported near b / 2^(1 / (2 S)).
// - angle: dominant gradient direction in radians [0, 2pi), counter-clockwise as displayed (y axis up), i.e.
//   OpenCV's KeyPoint::angle is 360 - degrees(angle).
// - Order: detection order (octave, layer, row, column, then orientation); strongest first when max_keypoints > 0.
// - Descriptors: 128 bytes, min(255, 512 v) of the normalised, 0.2-clamped, renormalised 4x4x8 histogram.
// threads > 1 runs gradients, orientations and descriptors on a fixed pool created here (the scale space and the
// extremum search stay on the calling thread); results are bit-identical for every thread count.
// Memory: about 9 float images of the first octave's size with first_octave -1 (which doubles each side), about 12
// with first_octave 0 (the candidate buffers weigh more there); see reserve().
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

  // Start-up reservation: allocates every buffer process() needs for any CV_8UC1 image within `capacity` (any
  // aspect ratio), so that warm calls allocate nothing whatever the image size (the caller's `out` is its own: reserve
  // it too). Kept and redone by set_options(). Memory, in float planes of the first octave's area F (F = 4 x the
  // input area with first_octave -1, else the input area): S x 4/3 kept Gaussian layers (all octaves), 2 1/4 scratch
  // Gaussian when there is more than one octave (S + 3 if first_octave > 0), the float input (first_octave -1), row
  // rings of a few dozen rows for the S + 2 DoG, the float or up-sampled input and the other scratch images
  // (SiftOptions::whole_planes: whole planes), plus row padding and ~13 bytes per input pixel of keypoint candidates;
  // with the defaults (S = 3) ~140 bytes per input pixel (measured: 42.8 MB for 640x480, first_octave -1; 15.4 MB
  // with first_octave 0; 10.4 MB with first_octave 0, octaves 1). Returns footprint_bytes().
  std::size_t reserve(const SiftCapacity& capacity);
  // Heap bytes the Sifter's buffers hold now.
  [[nodiscard]] std::size_t footprint_bytes() const;
  // process() calls that had to grow a buffer (an unreserved Sifter grows on its first calls; a reserved one only
  // for a job beyond its capacity, e.g. more candidates than reserved).
  [[nodiscard]] std::uint64_t growths() const;

  [[nodiscard]] const SiftOptions& options() const;
  Status set_options(const SiftOptions& options);

  // Timing split of the last call (monotonic ns).
  struct Timing {
    Nanos scale_space = 0;  // grey/float conversion, up-sampling, Gaussian and DoG images
    Nanos detection = 0;    // extrema, sub-pixel refinement, contrast and edge tests
    Nanos orientation = 0;  // orientation histograms (gradients computed in their windows)
    Nanos descriptors = 0;
  };
  [[nodiscard]] const Timing& last_timing() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::sift
