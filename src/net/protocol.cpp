#include "net/protocol.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace rangesift::net {
namespace {

// Explicit byte order: the layout is little-endian on every host (aarch64 and x86_64 are LE, but be exact).
template <class T>
void put(std::uint8_t* p, T v) noexcept {
  using U = std::make_unsigned_t<T>;
  const U u = std::bit_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
}
void put_f32(std::uint8_t* p, float v) noexcept { put(p, std::bit_cast<std::uint32_t>(v)); }

template <class T>
T get(const std::uint8_t* p) noexcept {
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>(u | (static_cast<U>(p[i]) << (8 * i)));
  return std::bit_cast<T>(u);
}
float get_f32(const std::uint8_t* p) noexcept { return std::bit_cast<float>(get<std::uint32_t>(p)); }

}  // namespace

void encode(const ResultDatagram& d, std::span<std::uint8_t, kDatagramBytes> out) noexcept {
  std::uint8_t* p = out.data();
  std::memcpy(p, kMagic.data(), kMagic.size());
  put<std::uint16_t>(p + 4, kProtocolVersion);
  put<std::uint16_t>(p + 6, static_cast<std::uint16_t>(kDatagramBytes));
  put<std::uint64_t>(p + 8, d.sequence);
  put<std::uint64_t>(p + 16, d.sid);
  put<std::uint64_t>(p + 24, d.frame_id);
  put<std::int32_t>(p + 32, d.object_id);
  put<std::int32_t>(p + 36, d.runner_up_id);
  put<std::uint32_t>(p + 40, d.votes);
  put<std::uint32_t>(p + 44, d.runner_up_votes);
  put<std::uint32_t>(p + 48, d.descriptors);
  put<std::int32_t>(p + 52, d.box_x);
  put<std::int32_t>(p + 56, d.box_y);
  put<std::int32_t>(p + 60, d.box_w);
  put<std::int32_t>(p + 64, d.box_h);
  put_f32(p + 68, d.range_mm);
  put_f32(p + 72, d.scale);
  put<std::int64_t>(p + 76, d.t_capture_ns);
  put<std::int64_t>(p + 84, d.t_publish_ns);
  put<std::uint32_t>(p + 92, d.flags);
}

Result<ResultDatagram> decode(std::span<const std::uint8_t> in) {
  if (in.size() < 8) {
    return fail(Errc::bad_input, "datagram of " + std::to_string(in.size()) + " bytes: shorter than the 8-byte header");
  }
  const std::uint8_t* p = in.data();
  if (std::memcmp(p, kMagic.data(), kMagic.size()) != 0) return fail(Errc::bad_input, "datagram: bad magic (not RSFT)");
  const auto version = get<std::uint16_t>(p + 4);
  if (version != kProtocolVersion) {
    return fail(Errc::unsupported, "datagram: protocol version " + std::to_string(version) + " (this build reads " +
                                       std::to_string(kProtocolVersion) + ")");
  }
  const auto length = get<std::uint16_t>(p + 6);
  if (length < kDatagramBytes || in.size() < length) {
    return fail(Errc::bad_input, "datagram: length field " + std::to_string(length) + ", received " +
                                     std::to_string(in.size()) + " bytes, need >= " + std::to_string(kDatagramBytes));
  }
  ResultDatagram d;
  d.sequence = get<std::uint64_t>(p + 8);
  d.sid = get<std::uint64_t>(p + 16);
  d.frame_id = get<std::uint64_t>(p + 24);
  d.object_id = get<std::int32_t>(p + 32);
  d.runner_up_id = get<std::int32_t>(p + 36);
  d.votes = get<std::uint32_t>(p + 40);
  d.runner_up_votes = get<std::uint32_t>(p + 44);
  d.descriptors = get<std::uint32_t>(p + 48);
  d.box_x = get<std::int32_t>(p + 52);
  d.box_y = get<std::int32_t>(p + 56);
  d.box_w = get<std::int32_t>(p + 60);
  d.box_h = get<std::int32_t>(p + 64);
  d.range_mm = get_f32(p + 68);
  d.scale = get_f32(p + 72);
  // A sender never puts NaN or infinity here; a datagram that does is damaged (and would print as "nan").
  if (!std::isfinite(d.range_mm) || !std::isfinite(d.scale)) {
    return fail(Errc::bad_input, "datagram: range_mm or scale is not a finite number");
  }
  d.t_capture_ns = get<std::int64_t>(p + 76);
  d.t_publish_ns = get<std::int64_t>(p + 84);
  d.flags = get<std::uint32_t>(p + 92);
  return d;
}

}  // namespace rangesift::net
