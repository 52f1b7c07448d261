#pragma once
// Connects the pipeline's Tap hooks to the iceoryx taps (src/tap): fused pairs, raw frames, segments and results
// go out on their services; object names come from the database so monitors need none. Built without iceoryx,
// or with taps off, every hook is a no-op.
#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "daemon/tap.hpp"
#include "db/database.hpp"
#include "tap/tap_sink.hpp"

namespace rangesift::daemon {

class Pipeline;

struct TapBridgeOptions {
  bool enabled = true;
  std::string roudi_config = "/etc/rangesift/roudi.toml";
  std::string instance = "rangesiftd";
};

// From the environment: RANGESIFT_TAPS=0 turns taps off, RANGESIFT_ROUDI_CONFIG, RANGESIFT_TAP_INSTANCE.
TapBridgeOptions tap_options_from_env();

class TapBridge final : public Tap {
 public:
  TapBridge(const config::Config& cfg, const TapBridgeOptions& options);
  // The pipeline whose stage table goes out with the results (set once it exists, before start()).
  void set_pipeline(const Pipeline* pipeline) noexcept { pipeline_ = pipeline; }
  [[nodiscard]] tap::TapSink& sink() noexcept { return *sink_; }

  void on_frame(std::string_view camera, const FrameMeta& meta, std::span<const std::byte> pixels) noexcept override;
  void on_frame_buffer(std::string_view camera, PooledBuffer& frame) noexcept override;
  void on_pair(const FrameMeta& colour, std::span<const std::byte> colour_pixels, const FrameMeta& range,
               std::span<const std::byte> range_pixels) noexcept override;
  void on_pair_buffers(PooledBuffer& colour, PooledBuffer& range) noexcept override;
  void release_buffers() noexcept override { sink_->release_buffers(); }
  void on_segments(std::span<const TapSegment> segments) noexcept override;
  void on_result(const net::ResultDatagram& result) noexcept override;

 private:
  std::unique_ptr<tap::TapSink> sink_;
  std::map<std::string, std::uint16_t, std::less<>> stream_ids_;
  std::optional<db::Database> database_;
  const Pipeline* pipeline_ = nullptr;
  // Broadcast thread only: the stage table, refreshed twice a second (Pipeline::stages() allocates).
  std::vector<std::string> stage_names_;
  std::vector<tap::StageStat> stages_;
  Nanos stages_at_ = 0;
};

}  // namespace rangesift::daemon
