// libFuzzer target: the recording parser on arbitrary bytes. It must never read out of bounds, loop forever or
// crash; the sanitizers (address, undefined) turn any such fault into a failure.
#include <cstddef>
#include <cstdint>
#include <span>

#include "record/parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rangesift::record;
  Parser parser(std::as_bytes(std::span(data, size)));
  if (parser.begin() != ParseStatus::ok) return 0;
  FrameView frame;
  std::uint64_t sum = 0;
  // Each record consumes at least one chunk header, so this loop is bounded by size / 40.
  while (parser.next(frame) == ParseStatus::ok) {
    if (!frame.image.empty()) sum += std::to_integer<std::uint8_t>(frame.image.back());
  }
  parser.rewind();
  (void)parser.next(frame);
  return sum == 0xffffffffffffffffull ? 1 : 0;
}
