#pragma once
// The thesis' workload (chapter 9.2), synthesised: one poster (a real photograph) at 2/3/4/5 m, centred, in front of
// a wall at 7 m, seen by a 1296x964 colour camera and a co-located 176x144 SR-3000-like range camera; each frame has
// its own noise seed (a short "recording" that loops).
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "daemon/scene.hpp"

namespace rangesift::bench::thesis {

struct Poster {
  std::string name;
  std::string ppm;  // binary PPM
};

struct WorkloadOptions {
  double hfov_deg = 47.5;        // the SR-3000's horizontal field of view; the colour camera shares it (co-located)
  double poster_width_mm = 700;  // a movie poster is ~690 mm wide
  double wall_mm = 7000;
  std::uint32_t seed = 9;
};

struct Frame {
  cv::Mat colour;  // CV_8UC3 BGR 1296x964
  cv::Mat range;   // CV_16UC1 mm 176x144 (0 dropout, 0xffff saturated)
  cv::Rect truth;  // the poster in colour pixels, clipped
};

class Workload {
 public:
  Workload(std::vector<Poster> posters, WorkloadOptions options);
  [[nodiscard]] std::size_t objects() const noexcept { return posters_.size(); }
  [[nodiscard]] const std::string& name(std::size_t i) const noexcept { return posters_[i].name; }
  // Frame `index` of the recording of poster `object` at `distance_mm`. Throws on an unreadable photograph.
  [[nodiscard]] Frame render(std::size_t object, double distance_mm, int index) const;
  [[nodiscard]] const daemon::Intrinsics& colour_intrinsics() const noexcept { return colour_; }
  [[nodiscard]] const WorkloadOptions& options() const noexcept { return options_; }

 private:
  std::vector<Poster> posters_;
  WorkloadOptions options_;
  daemon::Intrinsics colour_, range_;
};

}  // namespace rangesift::bench::thesis
