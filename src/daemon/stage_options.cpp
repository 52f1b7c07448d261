#include "daemon/stage_options.hpp"

namespace rangesift::daemon {

fusion::FuserOptions make_fuser_options(const config::Config& c) {
  fusion::FuserOptions o;
  o.max_gap_ns = ms_to_ns(c.fusion.max_gap_ms);
  return o;
}

segment::SegmenterOptions make_segmenter_options(const config::Config& c, const config::RuntimeParams& p) {
  segment::SegmenterOptions o;
  o.bins = p.bins;
  o.min_range_mm = static_cast<float>(c.segment.min_range_mm);
  o.max_range_mm = static_cast<float>(c.segment.max_range_mm);
  o.ignore_beyond_mm = static_cast<float>(c.segment.ignore_beyond_mm);
  o.max_area_fraction = static_cast<float>(c.segment.max_area_fraction);
  o.min_area_px = c.segment.min_area_px;
  o.morph_open = c.segment.morph_open;
  o.morph_close = c.segment.morph_close;
  o.merge_gap_mm = static_cast<float>(c.segment.merge_gap_mm);
  return o;
}

segment::Calibration make_calibration(const config::Config& c, const Intrinsics& colour, const Intrinsics& range) {
  const config::CalibrationSection& k = c.calibration;
  segment::Calibration cal;
  switch (k.mode) {
    case config::CalibrationMode::colocated:
      // Co-located, same optical axis, own focal lengths: colour = cx_c + (range - cx_r) * fx_c / fx_r, per axis
      // (the segment library's "linear" mode; pixel-edge coordinates, so cx = width / 2 maps exactly). With equal
      // fields of view this is the image-size ratio.
      cal.mode = segment::Calibration::Mode::linear;
      cal.scale_x = colour.fx / range.fx;
      cal.scale_y = colour.fy / range.fy;
      cal.offset_x = colour.cx - range.cx * cal.scale_x;
      cal.offset_y = colour.cy - range.cy * cal.scale_y;
      break;
    case config::CalibrationMode::linear:
      cal.mode = segment::Calibration::Mode::linear;
      cal.scale_x = k.scale_x;
      cal.scale_y = k.scale_y;
      cal.offset_x = k.offset_x;
      cal.offset_y = k.offset_y;
      break;
    case config::CalibrationMode::pinhole: {
      cal.mode = segment::Calibration::Mode::pinhole;
      auto intrinsics = [](const config::IntrinsicsSection& i) {
        return segment::PinholeIntrinsics{i.fx, i.fy, i.cx, i.cy, i.width, i.height};
      };
      cal.range = intrinsics(k.range);
      cal.colour = intrinsics(k.colour);
      cal.rotation = k.rotation;
      cal.translation_mm = k.translation_mm;
      cal.range_kind = k.radial ? segment::RangeKind::radial : segment::RangeKind::z_depth;
      break;
    }
  }
  return cal;
}

Intrinsics colocated_intrinsics(const config::Config& c, camera::Role role, cv::Size size) {
  double hfov = 60;
  for (const auto& cam : c.cameras) {
    if (cam.role != role || cam.driver != camera::Driver::synthetic) continue;
    if (auto it = cam.params.find("hfov_deg"); it != cam.params.end()) hfov = it->second;
  }
  return Intrinsics::from_hfov(size.width, size.height, hfov);
}

segment::RescaleOptions make_rescale_options(const config::Config& c, const config::RuntimeParams& p,
                                             const db::Database& db) {
  segment::RescaleOptions o;
  o.reference_distance_mm =
      static_cast<float>(p.reference_distance_mm > 0 ? p.reference_distance_mm : db.reference_distance_mm());
  if (o.reference_distance_mm <= 0) o.reference_distance_mm = 3000;
  o.allow_upscale = c.rescale.allow_upscale;
  o.to_grey = true;
  o.min_side_px = c.rescale.min_side_px;
  return o;
}

sift::SiftOptions make_sift_options(const config::Config& c, const config::RuntimeParams& p) {
  sift::SiftOptions o;
  o.first_octave = c.sift.first_octave;
  o.octaves = p.octaves;
  o.intervals = c.sift.intervals;
  o.sigma = static_cast<float>(c.sift.sigma);
  o.contrast_threshold = static_cast<float>(c.sift.contrast_threshold);
  o.edge_threshold = static_cast<float>(c.sift.edge_threshold);
  o.max_keypoints = c.sift.max_keypoints;
  o.threads = 1;  // parallelism comes from the worker threads
  return o;
}

search::SearchOptions make_search_options(const config::Config& c, const config::RuntimeParams& p) {
  search::SearchOptions o;
  o.cutoff = static_cast<float>(p.cutoff);
  o.min_votes = static_cast<std::uint32_t>(p.min_votes);
  o.min_margin = static_cast<float>(c.search.min_margin);
  o.ratio = static_cast<float>(c.search.ratio);
  o.verify_geometry = c.search.verify_geometry;
  o.min_inliers = static_cast<std::uint32_t>(c.search.min_inliers);
  return o;
}

net::Endpoint make_endpoint(const config::Config& c) {
  net::Endpoint e;
  e.mode = c.output.mode == config::OutputMode::broadcast   ? net::Mode::broadcast
           : c.output.mode == config::OutputMode::multicast ? net::Mode::multicast
                                                            : net::Mode::unicast;
  e.address = c.output.address;
  e.port = static_cast<std::uint16_t>(c.output.port);
  e.interface = c.output.interface;
  e.ttl = c.output.ttl;
  e.loopback = c.output.loopback;
  return e;
}

}  // namespace rangesift::daemon
