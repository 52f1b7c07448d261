#pragma once
// The results topic: one rangesift_msgs::msg::dds_::Detection_ per segment (idl/Detection.idl, laid out as the
// ROS 2 message rangesift_msgs/msg/Detection), reliable, on `dds.topic` ("rt/rangesift/detections").
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "dds/participant.hpp"
#include "net/protocol.hpp"

namespace rangesift::dds {

// The type name a ROS 2 node's middleware uses for rangesift_msgs/msg/Detection.
inline constexpr std::string_view kDetectionTypeName = "rangesift_msgs::msg::dds_::Detection_";
// Samples each side keeps for a slow peer before the oldest is replaced (reliable, keep-last).
inline constexpr int kDetectionHistory = 256;

struct Detection {
  net::ResultDatagram result;  // the same values the UDP datagram carries
  std::string object_name;     // "" = no object
  friend bool operator==(const Detection&, const Detection&) = default;
};

// Who keeps a writer's liveliness: Cyclone's own threads (automatic: the process and its link are up), or the
// writer's owner through assert_alive() and its writes (manual: the owner's loop is running, so a loop that hangs
// with its process still up is seen too).
enum class Liveliness : std::uint8_t { automatic, manual };

class DetectionWriter {
 public:
  // liveliness_lease_ns > 0: the writer's liveliness, of `kind`, has that lease (a worker's results writer), so
  // readers see it die within the lease; 0 = DDS default (automatic, infinite).
  static Result<DetectionWriter> open(std::shared_ptr<Participant> participant, const std::string& topic,
                                      Nanos liveliness_lease_ns = 0, Liveliness kind = Liveliness::automatic);
  DetectionWriter(DetectionWriter&&) noexcept;
  DetectionWriter& operator=(DetectionWriter&&) noexcept;
  ~DetectionWriter();

  Status publish(const net::ResultDatagram& d, std::string_view object_name);
  // Manual liveliness: "alive" for another lease (a publish() does the same). Cheap, allocation-free.
  Status assert_alive();
  // Readers currently matched (discovered and QoS-compatible).
  [[nodiscard]] std::size_t matched_readers() const;
  // The DDS type name on the wire (kDetectionTypeName) and the topic name, as Cyclone reports them.
  [[nodiscard]] std::string type_name() const;
  [[nodiscard]] std::string topic_name() const;
  // This writer's identity on the network (its DDS GUID folded to 64 bits, never 0): a worker's id, the value the
  // daemon puts in a segment's `worker` field (see endpoint_id() in worker_link.hpp for the reader's side).
  [[nodiscard]] std::uint64_t endpoint_id() const;

 private:
  struct Impl;
  explicit DetectionWriter(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

class DetectionReader {
 public:
  static Result<DetectionReader> open(std::shared_ptr<Participant> participant, const std::string& topic);
  DetectionReader(DetectionReader&&) noexcept;
  DetectionReader& operator=(DetectionReader&&) noexcept;
  ~DetectionReader();

  // Waits up to `timeout_ns` for data, then replaces `out` with every sample that arrived (possibly none).
  Status take(std::vector<Detection>& out, Nanos timeout_ns);
  [[nodiscard]] std::size_t matched_writers() const;
  // Matched writers whose liveliness holds (a killed or hung worker drops out once its lease expires).
  [[nodiscard]] std::size_t live_writers() const;

 private:
  struct Impl;
  explicit DetectionReader(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::dds
