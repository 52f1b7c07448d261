#pragma once
// The per-pixel work of the scale space, behind one table of function pointers:
// the Highway version (runtime-dispatched to the best SIMD target of the CPU)
// and a plain scalar reference that tests compare against.
#include <cstdint>
#include <vector>

#include "sift/keypoint_ops.hpp"
#include "sift/plane.hpp"

namespace rangesift::sift {

// A normalised symmetric Gaussian: taps[0] is the centre weight, taps[k] the
// weight at offsets +-k.
struct GaussKernel {
  std::vector<float> taps;
  [[nodiscard]] int radius() const noexcept { return static_cast<int>(taps.size()) - 1; }
};

// radius = round(kRadiusPerSigma * sigma), weights computed in double and
// normalised.
GaussKernel make_gauss_kernel(double sigma);

// Output rows per step of the SIMD blur (KernelScratch::row holds this many padded rows).
inline constexpr int kBlurRowGroup = 4;
// Columns on each side of the SIMD blur's row buffer: the radius, and at least this many, so that the buffer's
// columns start on a 64-byte boundary for the AVX-512 horizontal pass (its rows are 64-byte aligned).
inline constexpr int kBlurMinPad = 16;
[[nodiscard]] constexpr int blur_pad(int radius) { return radius > kBlurMinPad ? radius : kBlurMinPad; }

// Scratch a kernel call may use; owned by the caller so warm calls allocate
// nothing.
struct KernelScratch {
  Plane row;  // kBlurRowGroup padded rows (blur), one row (up-sampling)
};

struct Kernels {
  // Rows [y0, y1) of dst (already sized) = those of src (8-bit grey from row 0, `stride` bytes per row) as float
  // 0..255. In row bands, so that the first blur can follow it in one sweep.
  void (*u8_to_float_rows)(const std::uint8_t* src, std::ptrdiff_t stride, Plane& dst, int y0, int y1);
  // Rows [y0, y1) of the 2x up-sampled src into dst (already sized 2w x 2h), bilinear with aligned pixel centres:
  // dst(X) = src(X / 2 - 0.25), edges replicated. In row bands, so that the first blur can follow it in one sweep.
  void (*upsample2x_rows)(const Plane& src, Plane& dst, KernelScratch& scratch, int y0, int y1);
  // dst (w/2 x h/2) = src(2x, 2y).
  void (*downsample2x)(const Plane& src, Plane& dst);
  // Separable Gaussian, reflect-101 borders. dst must not alias src. If `dog` is given it also receives
  // dst - src (the difference of Gaussians) from the same pass.
  void (*gaussian_blur)(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog);
  // Rows [y0, y1) of out = a - b (out already sized as a).
  void (*subtract_rows)(const Plane& a, const Plane& b, Plane& out, int y0, int y1);
  // Columns x in [x0, x1) of row y of `cur` that are 26-neighbour extrema with
  // |v| > threshold (OpenCV's rule: v > 0 and >= all neighbours, or v < 0 and
  // <= all). Appends to `xs` in increasing order.
  void (*find_extrema_row)(const Plane& prev, const Plane& cur, const Plane& next, int y, int x0, int x1,
                           float threshold, std::vector<int>& xs);
  // find_extrema_row for every layer 1..layers of one row at once: dog holds layers + 2 planes, xs[l - 1] receives
  // layer l's columns. The SIMD version takes each plane's 3x3 maximum and minimum once for the (up to) three layers
  // that read it.
  void (*find_extrema_layers_row)(const Plane* dog, int layers, int y, int x0, int x1, float threshold,
                                  std::vector<int>* xs);
  // Adds the window's samples of the Gaussian image img (gradients as gradient_at) into the (guarded) descriptor
  // histogram's 4x4 cells; what it adds to the guard cells and bins (never read by descriptor_finish) is up to the
  // implementation.
  void (*descriptor_accumulate)(const Plane& img, const DescriptorGeometry& g, DescriptorScratch& scratch, float* hist);
  // The raw 36-bin orientation histogram of a window (orientation_histogram_scalar's contract).
  OrientationHistogramFn orientation_histogram;
  // gaussian_blur's output rows [y0, y1) only, into dst (and dog) already sized as src; reads the source rows
  // within the kernel radius of them (reflected at the edges). Lets the blurs of an octave run as one sweep.
  void (*gaussian_blur_rows)(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch,
                             Plane* dog, int y0, int y1);
};

const Kernels& simd_kernels();
const Kernels& scalar_kernels();
// Name of the Highway target simd_kernels() dispatches to on this CPU (e.g.
// "AVX3", "NEON").
const char* simd_target_name();

// Polynomial atan2 shared by both paths (max error ~1e-5 rad), result in [0,
// 2pi).
float atan2_positive(float y, float x);

}  // namespace rangesift::sift
