// libFuzzer target: the UDP result datagram decoder (what `rangesift listen` runs on every packet it gets).
// Any byte string must decode or be refused; a decoded datagram must re-encode to the same fields.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "net/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto d = rangesift::net::decode(std::span<const std::uint8_t>(data, size));
  if (!d) return 0;
  std::array<std::uint8_t, rangesift::net::kDatagramBytes> again{};
  rangesift::net::encode(*d, again);
  auto back = rangesift::net::decode(again);
  if (!back || !(*back == *d)) std::abort();  // decode/encode must round-trip
  return 0;
}
