#include "bench/thesis/workload.hpp"

#include <stdexcept>

namespace rangesift::bench::thesis {

Workload::Workload(std::vector<Poster> posters, WorkloadOptions options)
    : posters_(std::move(posters)),
      options_(options),
      colour_(daemon::Intrinsics::from_hfov(1296, 964, options.hfov_deg)),
      range_(daemon::Intrinsics::from_hfov(176, 144, options.hfov_deg)) {}

Frame Workload::render(std::size_t object, double distance_mm, int index) const {
  config::SceneSection section;
  section.wall_mm = options_.wall_mm;
  section.seed = options_.seed;
  config::SceneObject o;
  o.name = posters_[object].name;
  o.image = posters_[object].ppm;
  o.width_mm = options_.poster_width_mm;
  o.near_mm = o.far_mm = distance_mm;
  o.period_s = 0;  // stationary, as the thesis' recordings
  section.objects.push_back(o);
  auto scene = daemon::Scene::load(section, 0);
  if (!scene) throw std::runtime_error(scene.error().message());
  Frame f;
  const Nanos t = Nanos{index} * 33'333'333;
  f.colour.create(colour_.height, colour_.width, CV_8UC3);
  f.range.create(range_.height, range_.width, CV_16UC1);
  const auto seed = static_cast<std::uint32_t>(options_.seed * 7919u + static_cast<std::uint32_t>(index) * 104729u +
                                               static_cast<std::uint32_t>(distance_mm));
  (*scene)->render_colour(t, colour_, 2.0, seed, f.colour);
  daemon::RangeRender rr;  // SR-3000-like: 0.5 % range noise, 1 % dropouts, saturation beyond 7.5 m
  (*scene)->render_range(t, range_, rr, seed + 1, f.range);
  const cv::Rect2d r = (*scene)->rect(0, t, colour_);
  f.truth = cv::Rect(cv::Point(static_cast<int>(r.x), static_cast<int>(r.y)),
                     cv::Point(static_cast<int>(r.x + r.width), static_cast<int>(r.y + r.height))) &
            cv::Rect(0, 0, colour_.width, colour_.height);
  return f;
}

}  // namespace rangesift::bench::thesis
