#pragma once
// The thesis' three components (figure 5.1): a producer of 320x240 RGB frames at a fixed rate (or one at a time,
// synchronous mode), blur operators (OpenCV box blur, 5x5), and a receiver that logs sequence and latency.
#include <cstdint>
#include <vector>

#include "bench/transport/board.hpp"
#include "bench/transport/link.hpp"

namespace rangesift::bench {

struct ProducerConfig {
  std::uint64_t frames = 500;
  double fps = 50.0;
  bool synchronous = false;      // experiment 3: the next frame only after the receiver acknowledged this one
  Nanos drain_ns = 300'000'000;  // after the last frame: time for frames in flight to arrive
};

// The static image the producer repeats (content does not matter to the experiment; fixed seed).
const std::vector<std::byte>& test_image();

// `ops` box blurs, ping-ponging through `scratch` so the result ends in `dst` (fused operators, one stage).
void blur_ops(const std::byte* src, std::byte* dst, std::byte* scratch, int ops);

void run_producer(Outbox& out, Board& board, const ProducerConfig& config, int slot, bool whole_process);
void run_blur(Inbox& in, Outbox& out, int ops, Board& board, int slot, bool whole_process);
void run_receiver(Inbox& in, Board& board, int receiver, std::span<Nanos> latencies, bool synchronous, int slot,
                  bool whole_process);

}  // namespace rangesift::bench
