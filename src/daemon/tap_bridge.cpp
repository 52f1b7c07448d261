#include "daemon/tap_bridge.hpp"

#include <cstdlib>

#include "base/log.hpp"
#include "daemon/pipeline.hpp"
#include "net/protocol.hpp"
#include "tap/iceoryx_tap.hpp"

namespace rangesift::daemon {

TapBridgeOptions tap_options_from_env() {
  TapBridgeOptions o;
  if (const char* v = std::getenv("RANGESIFT_TAPS"); v != nullptr && std::string_view(v) == "0") o.enabled = false;
  if (const char* v = std::getenv("RANGESIFT_ROUDI_CONFIG"); v != nullptr && *v != '\0') o.roudi_config = v;
  if (const char* v = std::getenv("RANGESIFT_TAP_INSTANCE"); v != nullptr && *v != '\0') o.instance = v;
  return o;
}

TapBridge::TapBridge(const config::Config& cfg, const TapBridgeOptions& options) {
  tap::TapOptions o;
  o.instance = options.instance;
  o.roudi_config = options.roudi_config;
  std::uint64_t fused = 0;
  for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
    const auto& c = cfg.cameras[i];
    stream_ids_.emplace(c.name, static_cast<std::uint16_t>(i));
    fused += static_cast<std::uint64_t>(std::max(1, c.settings.width)) * std::max(1, c.settings.height) *
             static_cast<std::uint64_t>(bytes_per_pixel(c.settings.format));
  }
  o.max_fused_image_bytes = fused;
  sink_ = tap::make_tap_sink(o, options.enabled);
  if (options.enabled) {
    if (auto db = db::Database::open(cfg.search.database)) database_.emplace(std::move(*db));
  }
}

void TapBridge::on_frame(std::string_view camera, const FrameMeta& meta, std::span<const std::byte> pixels) noexcept {
  if (!sink_->attached()) return;
  const auto it = stream_ids_.find(camera);
  sink_->on_raw_copy(it == stream_ids_.end() ? 0 : it->second, meta, pixels);
}

void TapBridge::on_frame_buffer(std::string_view camera, PooledBuffer& frame) noexcept {
  // No copy here: the sink's own thread copies the frame (and drops it if it falls behind).
  if (!sink_->attached()) return;
  const auto it = stream_ids_.find(camera);
  sink_->on_raw(it == stream_ids_.end() ? 0 : it->second, frame);
}

void TapBridge::on_pair(const FrameMeta& colour, std::span<const std::byte> colour_pixels, const FrameMeta& range,
                        std::span<const std::byte> range_pixels) noexcept {
  if (!sink_->attached()) return;
  sink_->on_fused_copy(colour.frame_id, colour, colour_pixels, range, range_pixels);
}

void TapBridge::on_pair_buffers(PooledBuffer& colour, PooledBuffer& range) noexcept {
  // No copy here: the sink's own thread copies the pair (and drops it if it falls behind).
  if (!sink_->attached()) return;
  sink_->on_fused(colour.meta().frame_id, colour, range);
}

void TapBridge::on_segments(std::span<const TapSegment> segments) noexcept {
  if (!sink_->attached()) return;
  for (const auto& s : segments) {
    tap::SegmentInfo info;
    info.fused_id = s.frame_id;
    info.sid = static_cast<std::uint32_t>(s.sid);
    info.bin = static_cast<std::uint32_t>(s.bin);
    info.distance_m = s.range_mm / 1000.0f;
    info.box = {s.x, s.y, s.width, s.height};
    sink_->on_segment(info);
  }
}

void TapBridge::on_result(const net::ResultDatagram& d) noexcept {
  if (!sink_->attached()) return;
  const Nanos now = monotonic_ns();
  if (pipeline_ != nullptr && now - stages_at_ > 500'000'000) {
    stages_at_ = now;
    try {
      const auto views = pipeline_->stages();
      stage_names_.clear();
      stages_.clear();
      stage_names_.reserve(views.size());
      for (const auto& v : views) stage_names_.push_back(v.name);
      for (std::size_t i = 0; i < views.size(); ++i) {
        tap::StageStat st{stage_names_[i], views[i].perf};
        st.perf.drops += views[i].queue_drops;
        stages_.push_back(st);
      }
    } catch (...) {
      stages_.clear();  // out of memory: no stage table this time
    }
  }
  tap::ResultEntry e;
  e.sid = static_cast<std::uint32_t>(d.sid);
  e.box = {d.box_x, d.box_y, d.box_w, d.box_h};
  e.distance_m = d.range_mm / 1000.0f;
  e.votes = d.votes;
  if (database_ && d.object_id >= 0) e.object = database_->object_name(d.object_id);
  tap::ResultInfo info;
  info.fused_id = d.frame_id;
  info.t_capture_ns = d.t_capture_ns;
  info.t_result_ns = d.t_publish_ns;
  info.entries = std::span(&e, 1);
  info.stages = stages_;
  sink_->on_result(info);
}

}  // namespace rangesift::daemon
