#pragma once
// What the daemon hands to the taps. A plain interface: the default implementation does nothing (taps off, or a
// build without iceoryx), so the daemon calls it unconditionally. Every call is noexcept, returns at once and
// never blocks a stage: the iceoryx sink copies large frames on its own thread and drops rather than waits.
#include <cstdint>
#include <span>
#include <string_view>

#include "base/clock.hpp"
#include "base/frame.hpp"
#include "base/perf_counter.hpp"
#include "base/pool.hpp"

namespace rangesift::tap {

struct Box {
  std::int32_t x = 0, y = 0, width = 0, height = 0;  // colour-image pixels
};

// Pixels with their metadata; rows are meta.stride bytes apart.
struct ImageRef {
  const FrameMeta* meta = nullptr;
  std::span<const std::byte> pixels;
};

struct SegmentInfo {
  std::uint64_t fused_id = 0;
  std::uint32_t sid = 0;  // running segment id
  std::uint32_t bin = 0;  // range bin index
  float range_min_m = 0, range_max_m = 0, distance_m = 0;
  Box box;
  std::uint32_t pixel_count = 0;
  ImageRef image;  // the segment's colour crop (may be empty)
};

struct ResultEntry {
  std::uint32_t sid = 0;
  Box box;
  float distance_m = 0;
  std::uint32_t votes = 0;
  std::string_view object;  // empty = not recognised
};

struct StageStat {
  std::string_view name;
  PerfSnapshot perf;
};

struct ResultInfo {
  std::uint64_t fused_id = 0;
  Nanos t_capture_ns = 0;
  Nanos t_result_ns = 0;
  std::span<const ResultEntry> entries;
  std::span<const StageStat> stages;  // per-stage fps/latency/drops for monitors
};

class TapSink {
 public:
  virtual ~TapSink() = default;
  TapSink() = default;
  TapSink(const TapSink&) = delete;
  TapSink& operator=(const TapSink&) = delete;

  // Fuser output. The sink may keep a reference to both buffers (share()) until it has copied them off the
  // calling thread; it drops the oldest pending pair rather than hold more than a couple.
  virtual void on_fused(std::uint64_t /*fused_id*/, const PooledBuffer& /*colour*/,
                        const PooledBuffer& /*range*/) noexcept {}
  // One camera frame as captured (for `rangesift record --streams raw`), same ownership rule.
  virtual void on_raw(std::uint16_t /*stream_id*/, const PooledBuffer& /*frame*/) noexcept {}
  // The same with borrowed pixels (valid only during the call): copied at once into a loaned chunk on the
  // calling thread (one memcpy per frame, no allocation, no lock on the fused path).
  virtual void on_fused_copy(std::uint64_t /*fused_id*/, const FrameMeta& /*colour*/,
                             std::span<const std::byte> /*colour_pixels*/, const FrameMeta& /*range*/,
                             std::span<const std::byte> /*range_pixels*/) noexcept {}
  // May be called from several capture threads: one of them publishes, a concurrent one drops its frame.
  virtual void on_raw_copy(std::uint16_t /*stream_id*/, const FrameMeta& /*meta*/,
                           std::span<const std::byte> /*pixels*/) noexcept {}
  // The buffers' pools are about to go: give back every buffer kept from on_fused()/on_raw(), after any copy in
  // progress. Later hand-overs are still taken (a restarted pipeline has new pools).
  virtual void release_buffers() noexcept {}
  // Copied at once (segments are small).
  virtual void on_segment(const SegmentInfo& /*segment*/) noexcept {}
  virtual void on_result(const ResultInfo& /*result*/) noexcept {}

  // RouDi is stopping and has sent this process SIGTERM (see is_roudi_process()): the daemon calls this instead
  // of shutting down. Async-signal-safe. The iceoryx sink registers a helper process, not the daemon, so RouDi
  // signals the helper and this is only a guard.
  virtual void on_roudi_shutdown() noexcept {}

  // Whether samples currently reach subscribers' shared memory.
  [[nodiscard]] virtual bool attached() const noexcept { return false; }
};

// Whether `pid` is an iox-roudi process (reads /proc/<pid>/comm; async-signal-safe). A graceful RouDi stop
// SIGTERMs every registered process, and SIGKILLs it after --kill-delay: the daemon's SIGTERM handling asks this
// about the sender (siginfo si_pid / signalfd ssi_pid) and then calls TapSink::on_roudi_shutdown().
bool is_roudi_process(int pid) noexcept;

}  // namespace rangesift::tap
