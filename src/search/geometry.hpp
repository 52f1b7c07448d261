#pragma once
// Geometric verification of a voted object: RANSAC homography (planar objects: posters, covers, boxes) from the
// matched keypoints, as find-object does; the inlier count separates a real object from votes scattered by clutter.
// Eigen fixed-size maths only: no allocation.
#include <cstdint>
#include <span>

namespace rangesift::search {

struct PointMatch {
  float qx, qy;  // query keypoint
  float rx, ry;  // reference (database) keypoint
};

struct GeometryOptions {
  float threshold_px = 8.f;  // reprojection error in reference pixels
  std::uint32_t max_iterations = 500;
  std::uint64_t seed = 0x5eed;  // deterministic: the same matches give the same answer
};

// Number of inliers of the best homography found (0 if fewer than 4 matches or only degenerate samples).
std::uint32_t homography_inliers(std::span<const PointMatch> matches, const GeometryOptions& options = {});

}  // namespace rangesift::search
