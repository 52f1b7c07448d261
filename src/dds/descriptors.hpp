#pragma once
// Descriptors to remote searchers (`rangesift worker` with [offload] mode = "remote-search"):
// rangesift_msgs::msg::dds_::Descriptors_ (idl/Descriptors.idl) on "rt/rangesift/descriptors", best-effort keep-last
// kSegmentHistory like the segments. Searchers answer with Detection_ samples on "rt/rangesift/search_results" (a
// topic of their own, so the daemon never takes a SIFT worker for a searcher or the other way round), whose writers
// assert liveliness with kWorkerLeaseNs.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "dds/participant.hpp"

namespace rangesift::dds {

inline constexpr std::string_view kDescriptorsTopic = "rt/rangesift/descriptors";
inline constexpr std::string_view kSearchResultsTopic = "rt/rangesift/search_results";
inline constexpr std::size_t kDescriptorBytes = 128;         // = sift::kDescriptorBytes (src/dds does not link SIFT)
inline constexpr std::uint32_t kMaxDescriptorCount = 65536;  // 8 MB: beyond any segment; larger samples are refused

struct DescriptorSample {
  std::uint64_t sid = 0, frame_id = 0;
  std::int32_t box_x = 0, box_y = 0, box_w = 0, box_h = 0;
  float range_mm = 0, scale = 1;
  Nanos t_capture_ns = 0;
  std::uint32_t flags = 0;
  std::uint32_t count = 0;                // descriptors = keypoints
  std::vector<std::uint8_t> descriptors;  // count * kDescriptorBytes, row-major
  std::vector<float> xy;                  // count * 2: keypoint x, y (the search's geometry check)
  std::uint64_t worker = 0;               // the addressed searcher (DetectionWriter::endpoint_id()); 0 = any
  friend bool operator==(const DescriptorSample&, const DescriptorSample&) = default;
};

// Why `s` cannot go on the wire or be searched: sizes that do not fit `count`, or `count` over kMaxDescriptorCount.
// Empty = consistent.
[[nodiscard]] std::string descriptor_sample_problem(std::uint32_t count, std::size_t descriptor_bytes,
                                                    std::size_t xy_floats);

class DescriptorWriter {
 public:
  static Result<DescriptorWriter> open(std::shared_ptr<Participant> participant, const std::string& topic);
  DescriptorWriter(DescriptorWriter&&) noexcept;
  DescriptorWriter& operator=(DescriptorWriter&&) noexcept;
  ~DescriptorWriter();
  // Refuses a sample whose sizes do not fit its count (Errc::invalid_argument, naming the sizes).
  Status publish(const DescriptorSample& s);
  [[nodiscard]] std::size_t matched_readers() const;

 private:
  struct Impl;
  explicit DescriptorWriter(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

class DescriptorReader {
 public:
  static Result<DescriptorReader> open(std::shared_ptr<Participant> participant, const std::string& topic);
  DescriptorReader(DescriptorReader&&) noexcept;
  DescriptorReader& operator=(DescriptorReader&&) noexcept;
  ~DescriptorReader();
  // Waits up to `timeout_ns`, then replaces `out` with what arrived; samples whose sizes do not fit their count are
  // dropped, counted in `bad()`, and the last reason kept in `last_problem()`.
  Status take(std::vector<DescriptorSample>& out, Nanos timeout_ns);
  [[nodiscard]] std::uint64_t bad() const noexcept;
  [[nodiscard]] std::string last_problem() const;
  [[nodiscard]] std::size_t matched_writers() const;

 private:
  struct Impl;
  explicit DescriptorReader(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::dds
