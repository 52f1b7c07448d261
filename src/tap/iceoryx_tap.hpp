#pragma once
// The iceoryx taps of the daemon: the fused pairs, raw frames, segments and results, each on its own service
// ("rangesift", <instance>, "fused"|"raw"|"segments"|"results"), subscribers get drop-oldest queues.
//
// The daemon process itself never registers with RouDi: a helper child process (rangesift-tap-publisher,
// publisher_main.cpp) does, and publishes what this sink writes into a shared-memory region (shm_channel.hpp).
// iceoryx 2.0 lets a process register once for its lifetime, so this is what lets the taps re-attach after RouDi
// was killed and restarted: the helper exits when RouDi goes away, and the sink's own thread starts a new one
// once RouDi answers again (polled, so the 60 s blocking registration never happens in the daemon). A loan
// larger than every pool, or anything else going wrong inside iceoryx, ends the helper, not the daemon.
//
// Never on the critical path: on_fused() and on_raw() keep a reference to the pooled buffers and the sink's thread
// copies them into the region (drop-oldest: at most two pairs, and two frames per camera, held); nothing is copied
// while no subscriber listens.
#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "base/error.hpp"
#include "ipc/wake_signal.hpp"
#include "tap/roudi.hpp"
#include "tap/shm_channel.hpp"
#include "tap/tap_sink.hpp"
#include "tap/tap_wire.hpp"

namespace rangesift::tap {

struct TapOptions {
  std::string instance = "rangesiftd";                     // service instance: tells two daemons on one host apart
  std::string runtime_name;                                // iceoryx runtime name; default "<instance>-<pid>"
  std::string roudi_config = "/etc/rangesift/roudi.toml";  // the config RouDi runs with (mempool sizes)
  std::uint64_t max_fused_image_bytes = 0;  // colour + range image bytes at the configured sizes (start-up check)
  std::uint64_t max_segment_image_bytes = 0;
  Nanos retry_ns = 1'000'000'000;  // RouDi presence poll
  std::string helper_path;         // rangesift-tap-publisher; default: RANGESIFT_TAP_HELPER, install, build tree
  Nanos helper_start_timeout_ns = 10'000'000'000;  // a helper not ready by then is killed and started again
};

struct TapStats {
  std::uint64_t published = 0;
  std::uint64_t dropped = 0;      // pending pair replaced, the hand-off was busy, or the helper fell behind
  std::uint64_t loan_failed = 0;  // pool exhausted (subscribers hold everything)
  std::uint64_t too_large = 0;
  std::uint64_t helper_starts = 0;  // publisher helpers started (1 + re-attachments)
};

class IceoryxTapSink final : public TapSink {
 public:
  // Fails if the RouDi config cannot be read or its largest pool cannot take a fused sample of the configured
  // size: the caller runs without taps and says why (loaning it would abort the process).
  static Result<std::unique_ptr<IceoryxTapSink>> create(const TapOptions& options);
  ~IceoryxTapSink() override;  // after the pipeline threads have stopped calling

  void on_fused(std::uint64_t fused_id, const PooledBuffer& colour, const PooledBuffer& range) noexcept override;
  void on_raw(std::uint16_t stream_id, const PooledBuffer& frame) noexcept override;
  void on_fused_copy(std::uint64_t fused_id, const FrameMeta& colour, std::span<const std::byte> colour_pixels,
                     const FrameMeta& range, std::span<const std::byte> range_pixels) noexcept override;
  void on_raw_copy(std::uint16_t stream_id, const FrameMeta& meta, std::span<const std::byte> pixels) noexcept override;
  void on_segment(const SegmentInfo& segment) noexcept override;
  void on_result(const ResultInfo& result) noexcept override;
  void on_roudi_shutdown() noexcept override;
  void release_buffers() noexcept override;
  [[nodiscard]] bool attached() const noexcept override { return live_.load(std::memory_order_acquire); }

  [[nodiscard]] TapStats stats() const noexcept;
  [[nodiscard]] std::uint64_t max_payload() const noexcept { return max_payload_; }
  [[nodiscard]] int helper_pid() const noexcept;  // the current publisher helper (tests), -1 if none

  class Key {
    friend class IceoryxTapSink;
    Key() = default;
  };
  IceoryxTapSink(Key, const TapOptions& options, std::uint64_t max_payload, shm::Region region);

 private:
  struct Job {
    std::uint64_t id = 0;  // fused id
    PooledBuffer a, b;
  };
  static constexpr std::size_t kPending = 1;  // pairs waiting for the thread (plus the one it copies)
  // Raw frames waiting for the thread: one per camera stream (plus the one it copies). Streams beyond these
  // (more cameras than the product has) are copied on the calling thread.
  static constexpr std::size_t kRawStreams = 4;

  void run() noexcept;
  void supervise(Nanos now) noexcept;
  void spawn_helper() noexcept;
  void reap_helper(bool wait) noexcept;
  [[nodiscard]] bool wanted(shm::Channel c) const noexcept;
  bool write_fused(std::uint64_t fused_id, const FrameMeta& c, std::span<const std::byte> cpix, const FrameMeta& r,
                   std::span<const std::byte> rpix) noexcept;
  bool write_raw(std::uint16_t stream_id, const FrameMeta& m, std::span<const std::byte> pix) noexcept;

  TapOptions options_;
  std::uint64_t max_payload_;
  shm::Region region_;
  std::atomic<bool> live_{false};
  std::atomic<bool> stop_{false};
  // One producer per ring at a time: pipeline threads try_lock (and drop), the sink's thread locks.
  std::mutex fused_mutex_, raw_mutex_, segment_mutex_, result_mutex_;
  std::mutex jobs_mutex_;
  std::mutex copying_mutex_;  // the sink's thread holds it from taking a job until the job's buffers are back
  std::array<Job, kPending> jobs_;
  std::size_t job_count_ = 0;
  std::array<PooledBuffer, kRawStreams> raw_jobs_;  // under jobs_mutex_; index = stream id
  ipc::WakeSignal wake_;
  std::atomic<std::uint64_t> dropped_{0}, too_large_{0}, helper_starts_{0};
  std::uint64_t seq_fused_ = 0, seq_raw_ = 0, seq_segment_ = 0, seq_result_ = 0;  // under their ring's mutex
  // Sink thread only.
  std::atomic<int> helper_pid_{-1};
  Nanos helper_started_ = 0, next_spawn_ = 0;
  bool said_absent_ = false;
  std::uint32_t generation_ = 0;
  std::string runtime_name_;
  std::thread worker_;
};

// A sink for the daemon: the iceoryx one if it can be made, else the no-op one (the reason is logged once).
std::unique_ptr<TapSink> make_tap_sink(const TapOptions& options, bool enabled);

}  // namespace rangesift::tap
