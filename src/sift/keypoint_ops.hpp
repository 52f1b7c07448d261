#pragma once
// Per-keypoint steps after the scale space: sub-pixel refinement of a DoG
// extremum, the orientation histogram and the 4x4x8 descriptor. They read the
// DoG images and the precomputed gradient (magnitude, angle) images.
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
  // No octave below / above this one: a fit that leaves the layer range there keeps its layer and may lie up to
  // 1.5 layers out (as VLFeat), instead of being dropped in the hope that the neighbour octave finds it.
  bool open_below = false;
  bool open_above = false;
};

// Quadratic fit in (x, y, scale), at most 5 moves; rejects low contrast, edges
// and moves out of the octave. `dog` holds S+2 images; (layer, r, c) is the
// detected extremum. Returns false when rejected.
bool refine_extremum(std::span<const Plane> dog, const RefineParams& params, int layer, int r, int c, Candidate& out);

// Dominant orientations (radians, in the gradient images' y-up frame, [0,
// 2pi)): every smoothed-histogram peak
// >= 80 % of the maximum, parabolically interpolated. Returns how many were
// written to `angles`.
int orientations(const Plane& mag, const Plane& ori, int r, int c, float scale,
                 std::array<float, kOrientationBins>& angles);

struct DescriptorScratch {
  std::vector<float> weights_row, weights_col;
};

// 4x4x8 histogram with trilinear interpolation around (x, y) at `scale` (octave
// pixels) rotated by `angle`; normalised, clamped at 0.2, renormalised and
// quantised as min(255, 512 v).
void descriptor(const Plane& mag, const Plane& ori, float x, float y, float scale, float angle, std::uint8_t* out,
                DescriptorScratch& scratch);

}  // namespace rangesift::sift
