#pragma once
// The result datagram: one per segment, fixed little-endian layout, versioned. docs/protocol.md is the
// normative description (offsets, types, flags); this file implements exactly that table.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "base/clock.hpp"
#include "base/error.hpp"

namespace rangesift::net {

inline constexpr std::array<std::uint8_t, 4> kMagic{'R', 'S', 'F', 'T'};
inline constexpr std::uint16_t kProtocolVersion = 1;
inline constexpr std::size_t kDatagramBytes = 96;

// Bits of ResultDatagram::flags.
enum Flag : std::uint32_t {
  kRecognised = 1u << 0,       // object_id names an object (votes >= min_votes and margin held)
  kRescaled = 1u << 1,         // the segment was rescaled to the reference distance before SIFT
  kUpscaled = 1u << 2,         // ... and the scale factor is > 1
  kGeometryChecked = 1u << 3,  // votes were verified by a geometric fit
  kKeypointsCapped = 1u << 4,  // SIFT hit max_keypoints
  kQueueDropsBefore = 1u << 5, // frames were dropped on some edge since the previous datagram
};

struct ResultDatagram {
  std::uint64_t sequence = 0;      // per daemon run, +1 per datagram (gaps = lost datagrams)
  std::uint64_t sid = 0;           // running segment id
  std::uint64_t frame_id = 0;      // colour frame id the segment came from
  std::int32_t object_id = -1;     // database object index, -1 = none
  std::int32_t runner_up_id = -1;
  std::uint32_t votes = 0;
  std::uint32_t runner_up_votes = 0;
  std::uint32_t descriptors = 0;   // SIFT descriptors of the segment
  std::int32_t box_x = 0, box_y = 0, box_w = 0, box_h = 0;  // colour-image pixels
  float range_mm = 0;              // median range of the segment
  float scale = 1;                 // rescale factor applied (1 = none)
  Nanos t_capture_ns = 0;          // colour frame capture, CLOCK_MONOTONIC of the daemon's host
  Nanos t_publish_ns = 0;          // when the datagram was encoded
  std::uint32_t flags = 0;
  friend bool operator==(const ResultDatagram&, const ResultDatagram&) = default;
};

// Writes exactly kDatagramBytes into `out` (which must hold that many).
void encode(const ResultDatagram& d, std::span<std::uint8_t, kDatagramBytes> out) noexcept;
// Checks magic, version and length; a newer minor layout with a longer datagram is accepted (extra bytes ignored).
Result<ResultDatagram> decode(std::span<const std::uint8_t> in);

}  // namespace rangesift::net
