#pragma once
// Where a range-camera pixel lands in the colour image. Three modes (thesis 8.2.1 used the first two):
//  - colocated: no calibration given; both cameras share position and field of view, so a range pixel maps by the
//    image-size ratio (colour = range * colour_size / range_size).
//  - linear: the thesis' manual alignment, per axis colour = scale * range + offset (pixel units, range pixel edges).
//  - pinhole: intrinsics of both cameras plus the rigid transform range -> colour; each valid range pixel of a segment
//    is back-projected with its range value, transformed and projected into the colour image (Eigen), and the segment's
//    colour box is the bounding box of those points. Handles parallax, which the linear modes cannot.
#include <array>
#include <cstdint>
#include <string>

#include <opencv2/core/types.hpp>

#include "base/error.hpp"

namespace rangesift::segment {

struct PinholeIntrinsics {
  double fx = 0, fy = 0;  // focal lengths in pixels, > 0
  double cx = 0, cy = 0;  // principal point in pixels
  int width = 0, height = 0;  // the image size these intrinsics belong to (checked against the frames)
};

// What a range value measures: ToF cameras usually report the radial distance along the pixel's ray, Kinect-style and
// GenICam Coord3D_C the z coordinate.
enum class RangeKind : std::uint8_t { z_depth, radial };

struct Calibration {
  enum class Mode : std::uint8_t { colocated, linear, pinhole };
  Mode mode = Mode::colocated;

  // linear: colour_x = scale_x * range_x + offset_x, colour_y = scale_y * range_y + offset_y.
  double scale_x = 1, scale_y = 1;
  double offset_x = 0, offset_y = 0;

  // pinhole: p_colour = R * p_range + t, points in millimetres in each camera's frame (x right, y down, z forward).
  PinholeIntrinsics range;
  PinholeIntrinsics colour;
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, orthonormal with det +1
  std::array<double, 3> translation_mm{0, 0, 0};
  RangeKind range_kind = RangeKind::z_depth;
};

[[nodiscard]] std::string_view to_string(Calibration::Mode m) noexcept;

// Constructors that validate what they can without frame sizes.
Result<Calibration> make_colocated();
Result<Calibration> make_linear(double scale_x, double scale_y, double offset_x, double offset_y);
Result<Calibration> make_pinhole(const PinholeIntrinsics& range, const PinholeIntrinsics& colour,
                                 const std::array<double, 9>& rotation_row_major,
                                 const std::array<double, 3>& translation_mm, RangeKind kind = RangeKind::z_depth);

// Checks values only (finite, positive focal lengths, sane sizes, rotation orthonormal).
Status validate(const Calibration& calibration);
// Checks values and that the calibration fits frames of these sizes (pinhole intrinsics sizes match).
Status validate(const Calibration& calibration, cv::Size colour, cv::Size range);

// Largest image side accepted anywhere (guards against garbage sizes from a config file or a camera).
inline constexpr int kMaxImageSide = 16384;

}  // namespace rangesift::segment
