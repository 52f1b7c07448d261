#pragma once
// Per-keypoint steps after the scale space: sub-pixel refinement of a DoG
// extremum, the orientation histogram and the 4x4x8 descriptor. They read the
// DoG images and the Gaussian image of the keypoint's layer, whose gradient (magnitude, angle) they compute where
// their windows need it: storing whole gradient images cost more (two planes written per layer, then read back
// from memory) than computing the samples the windows visit.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sift/plane.hpp"

namespace rangesift::sift {

inline constexpr int kImageBorder = 5;  // extrema closer than this to the octave's edge are ignored (OpenCV)
inline constexpr int kOrientationBins = 36;

struct Candidate {
  int octave = 0;      // index into the computed octaves (0 = the first computed octave)
  int layer = 0;       // 1..S after refinement
  int r = 0, c = 0;    // integer position in the octave after refinement
  float x = 0, y = 0;  // refined position, octave pixels
  float scale = 0;     // sigma in octave pixels
  float xi = 0;        // sub-layer offset
  float response = 0;  // |DoG| at the refined extremum, image units / 255
};

struct RefineParams {
  int intervals = 3;
  float sigma = 1.6f;
  float contrast_threshold = 0.04f;
  float edge_threshold = 10.f;
};

// Quadratic fit in (x, y, scale) with at most 5 one-pixel moves in x and y (the layer stays, as in VLFeat);
// rejects offsets >= 1.5, low contrast, edges and moves into the border. `dog` holds S+2 images; (layer, r, c)
// is the detected extremum. Returns false when rejected.
// Rows below the detected one that refine_extremum may read (kMaxInterpSteps one-row moves, then the 3x3x3
// neighbourhood).
inline constexpr int kRefineRowReach = 5 + 1 + 1;
bool refine_extremum(std::span<const Plane> dog, const RefineParams& params, int layer, int r, int c, Candidate& out);

// Central-difference gradient of img at an interior pixel: dx = I(x+1)-I(x-1), dy = I(y-1)-I(y+1) (y up); magnitude
// and angle in [0, 2pi) (atan2_positive). The scalar reference of what the SIMD kernels compute per sample.
void gradient_at(const Plane& img, int y, int x, float& mag, float& ori);

// The raw orientation histogram of a window of the Gaussian image img: for y in [y0, y1], x in [x0, x1] (inside the
// one-pixel frame) adds wtab[y - r + rad] * wtab[x - c + rad] * mag(y, x) to bin round(36 ori(y, x) / 2pi) mod 36 of
// hist (36 bins, zeroed by the caller), with gradient_at's mag and ori.
struct OrientationWindow {
  int r = 0, c = 0, rad = 0;
  int y0 = 0, y1 = 0, x0 = 0, x1 = 0;
  const float* wtab = nullptr;  // 2 rad + 1 separable Gaussian weights
};
using OrientationHistogramFn = void (*)(const Plane& img, const OrientationWindow& w, float* hist);
void orientation_histogram_scalar(const Plane& img, const OrientationWindow& w, float* hist);
inline constexpr int kMaxOrientationRadius = 64;

// Asks for the first rows of orientations()'s window of (r, c, scale), so that a caller can fetch the next keypoint's
// while it works on this one (the windows of neighbouring keypoints share few columns).
void prefetch_orientation_window(const Plane& img, int r, int c, float scale);

// Dominant orientations (radians, in the image's y-up frame (gradient_at), [0, 2pi)): every smoothed-histogram peak
// >= 80 % of the maximum, parabolically interpolated. Returns how many were written to `angles`. `histogram` computes
// the raw histogram (the scalar reference or a SIMD kernel).
int orientations(const Plane& img, int r, int c, float scale, std::array<float, kOrientationBins>& angles,
                 OrientationHistogramFn histogram = orientation_histogram_scalar);

inline constexpr int kDescWidth = 4;  // d: 4x4 spatial cells
inline constexpr int kDescBins = 8;   // n: orientation bins per cell
// Histogram with a guard cell on each side and two guard orientation bins (trilinear spill-over).
inline constexpr int kDescHistLen = (kDescWidth + 2) * (kDescWidth + 2) * (kDescBins + 2);

struct DescriptorScratch {
  std::vector<float> weights_row, weights_col;  // separable Gaussian window
  Plane samples;                                // SIMD path: per-sample bin coordinates and weights
};

// Largest descriptor window half-size (pixels) for a keypoint of sigma below max_scale (octave pixels).
int descriptor_max_radius(float max_scale);
// Sizes `scratch` for every keypoint of sigma below max_scale, so later descriptors reuse it.
void reserve(DescriptorScratch& scratch, float max_scale);

// Where one keypoint's descriptor window lies and how it is rotated.
struct DescriptorGeometry {
  int px = 0, py = 0;          // centre pixel
  float fx = 0, fy = 0;        // sub-pixel offset of the true centre from it
  int radius = 0;              // window half-size in pixels
  float cos_t = 0, sin_t = 0;  // rotation, divided by the cell width
  float angle = 0;
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;  // window rows / columns (relative), clipped to the image interior
};

DescriptorGeometry descriptor_geometry(const Plane& img, float x, float y, float scale, float angle,
                                       DescriptorScratch& scratch);
// Columns of window row i (relative) that can fall inside the histogram; false if none.
bool descriptor_row_span(const DescriptorGeometry& g, int i, int& j_lo, int& j_hi);
void descriptor_accumulate_scalar(const Plane& img, const DescriptorGeometry& g, const DescriptorScratch& scratch,
                                  float* hist);
// Circular wrap, normalise, clamp at 0.2, renormalise, quantise as min(255, 512 v).
void descriptor_finish(float* hist, std::uint8_t* out);

// 4x4x8 histogram with trilinear interpolation around (x, y) at `scale` (octave pixels) rotated by `angle`;
// normalised, clamped at 0.2, renormalised and quantised as min(255, 512 v). Scalar reference.
void descriptor(const Plane& img, float x, float y, float scale, float angle, std::uint8_t* out,
                DescriptorScratch& scratch);

}  // namespace rangesift::sift
