#pragma once
// The consumer side of the taps (rangesift record / monitor, tests, the benchmark): subscribes to a daemon's
// services with small drop-oldest queues, hands out samples that release their chunk when destroyed, and
// decodes them with every offset checked against the sample size.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "base/frame.hpp"
#include "tap/tap_wire.hpp"

namespace rangesift::tap {

struct SubscribeOptions {
  std::string instance = "rangesiftd";
  std::string runtime_name;  // default "rangesift-<what>-<pid>"
  std::uint64_t queue_depth = 2;
  std::vector<WireKind> kinds = {WireKind::fused};
};

class TapSubscriber;

// One received sample; returns its chunk to the publisher's pool when destroyed.
class Sample {
 public:
  Sample() = default;
  Sample(Sample&& o) noexcept;
  Sample& operator=(Sample&& o) noexcept;
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  ~Sample();

  [[nodiscard]] std::span<const std::byte> bytes() const noexcept { return {data_, size_}; }
  [[nodiscard]] explicit operator bool() const noexcept { return data_ != nullptr; }

 private:
  friend class TapSubscriber;
  Sample(void* sub, const std::byte* data, std::size_t size) noexcept : sub_(sub), data_(data), size_(size) {}
  void* sub_ = nullptr;  // iox::popo::UntypedSubscriber*
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

// Decoded views into a sample (valid while the Sample lives).
struct ImageView {
  FrameMeta meta;  // stride = packed row bytes
  std::span<const std::byte> pixels;
};
struct FusedView {
  const WireFused* wire = nullptr;
  ImageView colour, range;
};
struct RawView {
  const WireRaw* wire = nullptr;
  ImageView image;
};
struct SegmentView {
  const WireSegment* wire = nullptr;
  std::optional<ImageView> image;
};

// Each checks magic, version, kind and bounds; an error names what is wrong.
Result<FusedView> decode_fused(std::span<const std::byte> sample);
Result<RawView> decode_raw(std::span<const std::byte> sample);
Result<SegmentView> decode_segment(std::span<const std::byte> sample);
Result<const WireResult*> decode_result(std::span<const std::byte> sample);

class TapSubscriber {
 public:
  // Errc::not_found if RouDi is not running (checked first: registering without it would block for 60 s).
  static Result<std::unique_ptr<TapSubscriber>> create(const SubscribeOptions& options);
  ~TapSubscriber();
  TapSubscriber(const TapSubscriber&) = delete;
  TapSubscriber& operator=(const TapSubscriber&) = delete;

  // The oldest queued sample of `kind`, if any.
  std::optional<Sample> take(WireKind kind) noexcept;
  // Sleeps until some subscribed service has data, or `timeout_ns`. False on timeout.
  bool wait(Nanos timeout_ns) noexcept;
  // Whether any publisher is connected to `kind`'s service.
  [[nodiscard]] bool connected(WireKind kind) const noexcept;

  struct Impl;
  explicit TapSubscriber(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

const char* event_name(WireKind kind) noexcept;

}  // namespace rangesift::tap
