#pragma once
// Synthetic ToF + colour scenes with known object boxes (the thesis' "posters at 2/3/4/5 m in front of a wall at
// 7 m"): a pinhole range camera looking at fronto-parallel (optionally tilted) planar rectangles in front of a wall,
// with Gaussian range noise, dropouts (0) and saturated pixels (0xffff). The colour camera is co-located with the same
// field of view (the Calibration default), so truth boxes in colour pixels are the range boxes scaled by the size ratio.
// Tests and benchmarks only; every parameter, including the seed, is in the options.
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace rangesift::segment::synthetic {

struct Object {
  float distance_mm = 3000;  // z of the plane at its centre
  float width_mm = 1000, height_mm = 800;
  float centre_x_mm = 0, centre_y_mm = 0;  // offset of the centre from the optical axis at that distance
  float tilt_x = 0;  // dz/dx of the plane (mm per mm): 0 = fronto-parallel
};

struct Options {
  cv::Size range_size{176, 144};   // SR4000-like
  cv::Size colour_size{1296, 964};
  double range_fx = 220.0;         // pixels; 176 px over a 43.6 degree horizontal field of view
  float wall_mm = 7000;            // 0 = no wall (no return behind the objects)
  float noise_sigma_mm = 10;       // Gaussian range noise
  float noise_relative = 0.002f;   // plus this fraction of the range (ToF noise grows with distance)
  float dropout_fraction = 0.02f;  // pixels set to 0 (no return)
  float saturated_fraction = 0.005f;  // pixels set to 0xffff (saturation)
  std::uint32_t seed = 1;
  std::vector<Object> objects;
};

struct Scene {
  cv::Mat range_mm;  // CV_16UC1 millimetres
  cv::Mat colour;    // CV_8UC3 BGR, textured objects on a textured wall
  std::vector<cv::Rect2d> truth_range;   // per object, pixel edges, before occlusion
  std::vector<cv::Rect2d> truth_colour;
};

Scene make_scene(const Options& options);

// Intersection over union of two boxes.
double iou(const cv::Rect2d& a, const cv::Rect2d& b);

}  // namespace rangesift::segment::synthetic
