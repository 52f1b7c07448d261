#include "segment/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace rangesift::segment::synthetic {

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

Scene make_scene(const Options& o) {
  Scene scene;
  std::mt19937 rng(o.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  const int w = o.range_size.width, h = o.range_size.height;
  const double cx = w / 2.0, cy = h / 2.0;  // principal point at the centre (pixel edges)
  const double sx = static_cast<double>(o.colour_size.width) / w;
  const double sy = static_cast<double>(o.colour_size.height) / h;

  for (const auto& obj : o.objects) {
    const double x0 = cx + o.range_fx * (obj.centre_x_mm - obj.width_mm / 2) / obj.distance_mm;
    const double x1 = cx + o.range_fx * (obj.centre_x_mm + obj.width_mm / 2) / obj.distance_mm;
    const double y0 = cy + o.range_fx * (obj.centre_y_mm - obj.height_mm / 2) / obj.distance_mm;
    const double y1 = cy + o.range_fx * (obj.centre_y_mm + obj.height_mm / 2) / obj.distance_mm;
    scene.truth_range.emplace_back(x0, y0, x1 - x0, y1 - y0);
    scene.truth_colour.emplace_back(x0 * sx, y0 * sy, (x1 - x0) * sx, (y1 - y0) * sy);
  }

  // Range: nearest surface along each pixel-centre ray.
  scene.range_mm.create(o.range_size, CV_16UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double u = x + 0.5, v = y + 0.5;
      double z = o.wall_mm > 0 ? o.wall_mm : 0.0;
      for (std::size_t i = 0; i < o.objects.size(); ++i) {
        const auto& obj = o.objects[i];
        const auto& t = scene.truth_range[i];
        if (u < t.x || u >= t.x + t.width || v < t.y || v >= t.y + t.height) continue;
        const double xmm = (u - cx) / o.range_fx * obj.distance_mm - obj.centre_x_mm;
        const double zo = obj.distance_mm + obj.tilt_x * xmm;
        if (z == 0 || zo < z) z = zo;
      }
      std::uint16_t value = 0;
      if (z > 0) {
        const double sigma = o.noise_sigma_mm + o.noise_relative * z;
        value = static_cast<std::uint16_t>(std::clamp(z + sigma * gauss(rng), 1.0, 65534.0));
      }
      const float r = unit(rng);
      if (r < o.dropout_fraction) {
        value = 0;
      } else if (r < o.dropout_fraction + o.saturated_fraction) {
        value = 0xffff;
      }
      scene.range_mm.at<std::uint16_t>(y, x) = value;
    }
  }

  // Colour: smooth random texture on the wall, a different, stronger one on each object (so SIFT finds something).
  // Coarse noise, smoothly upsampled: cheap even at 1296x964.
  cv::Mat noise(cv::Size(std::max(1, o.colour_size.width / 8), std::max(1, o.colour_size.height / 8)), CV_8UC3);
  cv::theRNG().state = o.seed;
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::resize(noise, scene.colour, o.colour_size, 0, 0, cv::INTER_CUBIC);
  cv::addWeighted(scene.colour, 0.5, cv::Mat(o.colour_size, CV_8UC3, cv::Scalar(170, 180, 190)), 0.5, 0, scene.colour);
  // Far to near, so nearer objects paint over farther ones.
  std::vector<std::size_t> order(o.objects.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return o.objects[a].distance_mm > o.objects[b].distance_mm; });
  for (std::size_t i : order) {
    const cv::Rect box = cv::Rect(scene.truth_colour[i]) & cv::Rect(0, 0, o.colour_size.width, o.colour_size.height);
    if (box.area() <= 0) continue;
    const int cell = 3 + static_cast<int>(i % 4);  // texture grain in pixels, different per object
    cv::Mat coarse(cv::Size(std::max(1, box.width / cell), std::max(1, box.height / cell)), CV_8UC3);
    cv::randu(coarse, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::Mat tex;
    cv::resize(coarse, tex, box.size(), 0, 0, cv::INTER_CUBIC);
    cv::normalize(tex, tex, 0, 255, cv::NORM_MINMAX);
    tex.copyTo(scene.colour(box));
    cv::rectangle(scene.colour, box, cv::Scalar(20, 20, 20), 3);
  }
  return scene;
}

}  // namespace rangesift::segment::synthetic
