#include "segment/calibration.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <Eigen/LU>

namespace rangesift::segment {
namespace {

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

Status check_finite(const char* field, double v) {
  if (!std::isfinite(v)) return fail(Errc::invalid_argument, std::string("calibration: ") + field + " is not finite");
  return {};
}

Status check_intrinsics(const char* which, const PinholeIntrinsics& k) {
  const std::string w(which);
  for (auto [name, v] : {std::pair{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}) {
    if (!std::isfinite(v)) return fail(Errc::invalid_argument, "calibration: " + w + "." + name + " is not finite");
  }
  if (k.fx <= 0 || k.fy <= 0) {
    return fail(Errc::invalid_argument,
                "calibration: " + w + fmt(" focal lengths must be > 0 (fx=%g, fy=%g)", k.fx, k.fy));
  }
  if (k.width <= 0 || k.height <= 0 || k.width > kMaxImageSide || k.height > kMaxImageSide) {
    return fail(Errc::invalid_argument,
                "calibration: " + w + fmt(" image size %gx%g is not in 1..16384", k.width, k.height));
  }
  // A principal point far outside the image means swapped or mistyped values.
  if (k.cx < -k.width || k.cx > 2.0 * k.width || k.cy < -k.height || k.cy > 2.0 * k.height) {
    return fail(Errc::invalid_argument,
                "calibration: " + w + fmt(" principal point (%g, %g) is far outside the image", k.cx, k.cy));
  }
  return {};
}

}  // namespace

std::string_view to_string(Calibration::Mode m) noexcept {
  switch (m) {
    case Calibration::Mode::colocated: return "colocated";
    case Calibration::Mode::linear: return "linear";
    case Calibration::Mode::pinhole: return "pinhole";
  }
  return "?";
}

Status validate(const Calibration& c) {
  switch (c.mode) {
    case Calibration::Mode::colocated:
      return {};
    case Calibration::Mode::linear: {
      for (auto [name, v] : {std::pair{"scale_x", c.scale_x}, {"scale_y", c.scale_y}, {"offset_x", c.offset_x},
                             {"offset_y", c.offset_y}}) {
        if (auto s = check_finite(name, v); !s) return s;
      }
      if (c.scale_x <= 0 || c.scale_y <= 0) {
        return fail(Errc::invalid_argument,
                    fmt("calibration: linear scale must be > 0 (scale_x=%g, scale_y=%g)", c.scale_x, c.scale_y));
      }
      return {};
    }
    case Calibration::Mode::pinhole: {
      if (auto s = check_intrinsics("range", c.range); !s) return s;
      if (auto s = check_intrinsics("colour", c.colour); !s) return s;
      for (std::size_t i = 0; i < 9; ++i) {
        if (!std::isfinite(c.rotation[i])) {
          return fail(Errc::invalid_argument, fmt("calibration: rotation[%g] is not finite", static_cast<double>(i)));
        }
      }
      for (std::size_t i = 0; i < 3; ++i) {
        if (!std::isfinite(c.translation_mm[i])) {
          return fail(Errc::invalid_argument,
                      fmt("calibration: translation_mm[%g] is not finite", static_cast<double>(i)));
        }
      }
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(c.rotation.data());
      const double orth = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
      const double det = r.determinant();
      if (orth > 1e-3 || std::abs(det - 1.0) > 1e-3) {
        return fail(Errc::invalid_argument,
                    fmt("calibration: rotation is not a rotation (|R*R^T - I| = %g, det = %g)", orth, det));
      }
      return {};
    }
  }
  return fail(Errc::invalid_argument, "calibration: unknown mode");
}

Status validate(const Calibration& c, cv::Size colour, cv::Size range) {
  if (colour.width <= 0 || colour.height <= 0 || colour.width > kMaxImageSide || colour.height > kMaxImageSide) {
    return fail(Errc::invalid_argument,
                fmt("colour image size %gx%g is not in 1..16384", colour.width, colour.height));
  }
  if (range.width <= 0 || range.height <= 0 || range.width > kMaxImageSide || range.height > kMaxImageSide) {
    return fail(Errc::invalid_argument, fmt("range image size %gx%g is not in 1..16384", range.width, range.height));
  }
  if (auto s = validate(c); !s) return s;
  if (c.mode == Calibration::Mode::pinhole) {
    if (c.range.width != range.width || c.range.height != range.height) {
      return fail(Errc::invalid_argument,
                  fmt("calibration: range intrinsics are for %gx%g", c.range.width, c.range.height) +
                      fmt(" but the range image is %gx%g", range.width, range.height));
    }
    if (c.colour.width != colour.width || c.colour.height != colour.height) {
      return fail(Errc::invalid_argument,
                  fmt("calibration: colour intrinsics are for %gx%g", c.colour.width, c.colour.height) +
                      fmt(" but the colour image is %gx%g", colour.width, colour.height));
    }
  }
  return {};
}

Result<Calibration> make_colocated() { return Calibration{}; }

Result<Calibration> make_linear(double scale_x, double scale_y, double offset_x, double offset_y) {
  Calibration c;
  c.mode = Calibration::Mode::linear;
  c.scale_x = scale_x;
  c.scale_y = scale_y;
  c.offset_x = offset_x;
  c.offset_y = offset_y;
  if (auto s = validate(c); !s) return std::unexpected(s.error());
  return c;
}

Result<Calibration> make_pinhole(const PinholeIntrinsics& range, const PinholeIntrinsics& colour,
                                 const std::array<double, 9>& rotation_row_major,
                                 const std::array<double, 3>& translation_mm, RangeKind kind) {
  Calibration c;
  c.mode = Calibration::Mode::pinhole;
  c.range = range;
  c.colour = colour;
  c.rotation = rotation_row_major;
  c.translation_mm = translation_mm;
  c.range_kind = kind;
  if (auto s = validate(c); !s) return std::unexpected(s.error());
  return c;
}

}  // namespace rangesift::segment
