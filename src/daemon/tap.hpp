#pragma once
// Where recorders and zero-copy taps plug into the pipeline without touching stage code: the stage threads call
// these hooks with borrowed data (valid only during the call). The default does nothing; a tap must not block.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "base/frame.hpp"
#include "base/pool.hpp"

namespace rangesift::net {
struct ResultDatagram;
}

namespace rangesift::daemon {

struct TapSegment {  // what the segment stage found, independent of the segment library's types
  std::uint64_t sid = 0;
  std::uint64_t frame_id = 0;
  int x = 0, y = 0, width = 0, height = 0;  // colour pixels
  float range_mm = 0;
  int bin = 0;
};

class Tap {
 public:
  virtual ~Tap() = default;
  // Capture threads (one per camera), after a frame arrived.
  virtual void on_frame(std::string_view /*camera*/, const FrameMeta& /*meta*/,
                        std::span<const std::byte> /*pixels*/) noexcept {}
  // Capture threads, the same frame as its pool buffer: a tap that copies on its own thread keeps a reference
  // (share()) instead of copying on the capture thread, and gives it back soon. Default: the hook above.
  virtual void on_frame_buffer(std::string_view camera, PooledBuffer& frame) noexcept {
    on_frame(camera, frame.meta(), frame.data());
  }
  // Fusion thread, for each colour/range pair it forms.
  virtual void on_pair(const FrameMeta& /*colour*/, std::span<const std::byte> /*colour_pixels*/,
                       const FrameMeta& /*range*/, std::span<const std::byte> /*range_pixels*/) noexcept {}
  // Fusion thread, the same pair as its pool buffers: a tap that copies on its own thread keeps a reference
  // (share()) instead of copying on the fusion thread, and must give it back soon (the pool is sized for the
  // pipeline). Default: the borrowed-pixel hook above.
  virtual void on_pair_buffers(PooledBuffer& colour, PooledBuffer& range) noexcept {
    on_pair(colour.meta(), colour.data(), range.meta(), range.data());
  }
  // The pipeline has stopped and is about to free its pools: give back every pool buffer still held (share()d
  // above) and wait for a copy in progress to finish.
  virtual void release_buffers() noexcept {}
  // Segment thread, once per frame pair.
  virtual void on_segments(std::span<const TapSegment> /*segments*/) noexcept {}
  // Broadcast thread, for each datagram sent.
  virtual void on_result(const net::ResultDatagram& /*result*/) noexcept {}
};

}  // namespace rangesift::daemon
