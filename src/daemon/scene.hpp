#pragma once
// The synthetic scene: planar posters textured with real photographs, fronto-parallel in front of a wall, each
// moving along its line of sight between two distances. A pure function of time, so the colour and the range
// camera render it independently at their own capture times and the broadcast stage can ask what was really
// there (ground truth for the demo's accuracy figure).
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "config/config.hpp"

namespace rangesift::daemon {

// Pinhole camera, co-located with every other camera of the scene (same centre, same optical axis).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  static Intrinsics from_hfov(int width, int height, double hfov_deg);
};

struct RangeRender {
  double unit_mm = 1;
  std::uint16_t invalid_high = 0xffff;
  double max_range_mm = 7500;      // beyond: saturation value
  double noise_fraction = 0.005;   // Gaussian sigma as a fraction of the range
  double dropout_fraction = 0.01;  // pixels returning 0
};

class Scene {
 public:
  // Loads the posters' photographs (binary PPM). Throws nothing; errors name the file.
  static Result<std::shared_ptr<const Scene>> load(const config::SceneSection& section, Nanos t0_ns);

  [[nodiscard]] std::size_t size() const noexcept { return posters_.size(); }
  [[nodiscard]] const std::string& name(std::size_t i) const noexcept { return posters_[i].name; }
  [[nodiscard]] double distance_mm(std::size_t i, Nanos t) const noexcept;
  // Poster i's rectangle in a camera's pixels at time t (may extend past the image).
  [[nodiscard]] cv::Rect2d rect(std::size_t i, Nanos t, const Intrinsics& k) const noexcept;

  // `out` must be k.height x k.width CV_8UC3 (BGR); writes every pixel. `noise_seed` varies per frame.
  void render_colour(Nanos t, const Intrinsics& k, double noise_amplitude, std::uint32_t noise_seed,
                     cv::Mat& out) const;
  // `out` must be k.height x k.width CV_16UC1.
  void render_range(Nanos t, const Intrinsics& k, const RangeRender& r, std::uint32_t noise_seed, cv::Mat& out) const;

  // The poster that covers most of `box` (colour pixels) at time t, if it covers at least half of it; else -1.
  [[nodiscard]] int ground_truth(Nanos t, const Intrinsics& colour, const cv::Rect& box) const noexcept;

 private:
  struct Poster {
    std::string name;
    std::vector<cv::Mat> mips;  // BGR, level 0 = the photograph, each level half the previous
    double width_mm = 0, height_mm = 0;
    config::SceneObject spec;
  };
  Scene() = default;
  std::vector<Poster> posters_;
  double wall_mm_ = 7000;
  Nanos t0_ns_ = 0;
  std::vector<float> gauss_;    // N(0,1) table, power-of-two size
  std::vector<float> uniform_;  // U(0,1) table, same size
};

// Reads a binary PPM (P6, maxval 255) into BGR.
Result<cv::Mat> read_ppm(const std::string& path);

}  // namespace rangesift::daemon
