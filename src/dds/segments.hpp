#pragma once
// Segments to remote workers (`rangesift worker`): rangesift_msgs::msg::dds_::Segment_ (idl/Segment.idl) on
// "rt/rangesift/segments", best-effort keep-last kSegmentHistory (freshest wins, as on board). Workers answer with
// Detection_ samples on "rt/rangesift/worker_results", whose writers assert manual liveliness with kWorkerLeaseNs.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "dds/participant.hpp"

namespace rangesift::dds {

inline constexpr std::string_view kSegmentsTopic = "rt/rangesift/segments";
inline constexpr std::string_view kWorkerResultsTopic = "rt/rangesift/worker_results";
inline constexpr int kSegmentHistory = 4;
inline constexpr Nanos kWorkerLeaseNs = 1'000'000'000;

struct SegmentSample {
  std::uint64_t sid = 0, frame_id = 0;
  std::int32_t box_x = 0, box_y = 0, box_w = 0, box_h = 0;
  float range_mm = 0, scale = 1;
  Nanos t_capture_ns = 0;
  std::uint32_t flags = 0;
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // 8-bit grey, row-major, width * height
  std::uint64_t worker = 0;          // the addressed worker (DetectionWriter::endpoint_id()); 0 = any
  friend bool operator==(const SegmentSample&, const SegmentSample&) = default;
};

class SegmentWriter {
 public:
  static Result<SegmentWriter> open(std::shared_ptr<Participant> participant, const std::string& topic);
  SegmentWriter(SegmentWriter&&) noexcept;
  SegmentWriter& operator=(SegmentWriter&&) noexcept;
  ~SegmentWriter();
  // Refuses a sample whose pixel count is not width * height (Errc::invalid_argument).
  Status publish(const SegmentSample& s);
  [[nodiscard]] std::size_t matched_readers() const;

 private:
  struct Impl;
  explicit SegmentWriter(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

class SegmentReader {
 public:
  static Result<SegmentReader> open(std::shared_ptr<Participant> participant, const std::string& topic);
  SegmentReader(SegmentReader&&) noexcept;
  SegmentReader& operator=(SegmentReader&&) noexcept;
  ~SegmentReader();
  // Waits up to `timeout_ns`, then replaces `out` with what arrived; samples whose pixel count does not match their
  // size are dropped and counted in `bad()`.
  Status take(std::vector<SegmentSample>& out, Nanos timeout_ns);
  [[nodiscard]] std::uint64_t bad() const noexcept;
  [[nodiscard]] std::size_t matched_writers() const;

 private:
  struct Impl;
  explicit SegmentReader(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::dds
