#pragma once
// What travels between the pipeline's components: a 128-byte header the components stamp, then the pixels
// of one 320x240 RGB frame (the thesis' chapter 5 stream). Every transport moves exactly kMessageBytes.
#include <cstddef>
#include <cstdint>

#include "base/clock.hpp"

namespace rangesift::bench {

inline constexpr int kWidth = 320;
inline constexpr int kHeight = 240;
inline constexpr std::size_t kPixelBytes = std::size_t{kWidth} * kHeight * 3;
inline constexpr std::size_t kHeaderBytes = 128;
inline constexpr std::size_t kMessageBytes = kHeaderBytes + kPixelBytes;
inline constexpr std::uint64_t kMagic = 0x52534245'4e434831ull;  // "RSBENCH1"
inline constexpr int kMaxStamps = 12;

struct WireHeader {
  std::uint64_t magic = kMagic;
  std::uint64_t seq = 0;       // producer's sequence number; gaps at the receiver are drops
  Nanos t_produce_ns = 0;      // CLOCK_MONOTONIC: comparable across processes on one host
  std::uint32_t stamps = 0;    // how many components stamped t_stage_ns
  std::uint32_t pipeline = 0;  // which parallel pipeline (experiment 2); 0 otherwise
  Nanos t_stage_ns[kMaxStamps] = {};
};
static_assert(sizeof(WireHeader) <= kHeaderBytes);

inline WireHeader* header_of(std::byte* message) noexcept { return reinterpret_cast<WireHeader*>(message); }
inline const WireHeader* header_of(const std::byte* message) noexcept {
  return reinterpret_cast<const WireHeader*>(message);
}
inline std::byte* pixels_of(std::byte* message) noexcept { return message + kHeaderBytes; }
inline const std::byte* pixels_of(const std::byte* message) noexcept { return message + kHeaderBytes; }

}  // namespace rangesift::bench
