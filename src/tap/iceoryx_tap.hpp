#pragma once
// The iceoryx implementation of TapSink: zero-copy publishers (loan -> fill -> publish) for the fused pairs,
// raw frames, segments and results, each its own service ("rangesift", <instance>, "fused"|"raw"|"segments"|
// "results"), subscribers get drop-oldest queues.
//
// Never on the critical path: a background thread attaches to RouDi once it is present (polled, so the 60 s
// blocking registration never happens), and copies fused/raw frames into loaned chunks off the stage threads.
// If RouDi dies, publishing stops and the pipeline runs on. iceoryx 2.0 cannot register a process twice, so
// after RouDi was restarted the taps come back with the next daemon start (said in the log).
#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "base/error.hpp"
#include "ipc/wake_signal.hpp"
#include "tap/roudi.hpp"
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
};

struct TapStats {
  std::uint64_t published = 0;
  std::uint64_t dropped = 0;      // pending pair replaced, or the hand-off was busy
  std::uint64_t loan_failed = 0;  // pool exhausted (subscribers hold everything) or sample too large
  std::uint64_t too_large = 0;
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
  [[nodiscard]] bool attached() const noexcept override { return live_.load(std::memory_order_acquire); }

  [[nodiscard]] TapStats stats() const noexcept;
  [[nodiscard]] std::uint64_t max_payload() const noexcept { return max_payload_; }

  struct Publishers;  // iceoryx types stay in the .cpp
  class Key {
    friend class IceoryxTapSink;
    Key() = default;
  };
  IceoryxTapSink(Key, const TapOptions& options, std::uint64_t max_payload);

 private:
  struct Job {
    WireKind kind = WireKind::fused;
    std::uint64_t id = 0;  // fused id or stream id
    PooledBuffer a, b;
  };
  static constexpr std::size_t kPending = 4;

  void run() noexcept;
  void attach() noexcept;
  void publish_job(Job& job) noexcept;
  void publish_fused(std::uint64_t fused_id, const FrameMeta& c, std::span<const std::byte> cpix, const FrameMeta& r,
                     std::span<const std::byte> rpix) noexcept;
  void publish_raw(std::uint16_t stream_id, const FrameMeta& m, std::span<const std::byte> pix) noexcept;
  void push_job(Job&& job) noexcept;

  TapOptions options_;
  std::uint64_t max_payload_;
  std::unique_ptr<Publishers> pubs_;
  std::atomic<bool> live_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> roudi_stopping_{false};
  std::mutex jobs_mutex_;
  std::mutex raw_mutex_;  // the raw publisher is shared by the capture threads (try_lock only)
  std::array<Job, kPending> jobs_;
  std::size_t job_head_ = 0, job_count_ = 0;
  ipc::WakeSignal wake_;
  std::atomic<std::uint64_t> published_{0}, dropped_{0}, loan_failed_{0}, too_large_{0};
  std::uint64_t seq_fused_ = 0, seq_raw_ = 0;       // worker thread
  std::uint64_t seq_segment_ = 0, seq_result_ = 0;  // their stage threads
  std::thread worker_;
};

// A sink for the daemon: the iceoryx one if it can be made, else the no-op one (the reason is logged once).
std::unique_ptr<TapSink> make_tap_sink(const TapOptions& options, bool enabled);

}  // namespace rangesift::tap
