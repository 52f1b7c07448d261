#pragma once
// In-process hop: pool buffers travel between threads as 4-byte tokens through a drop-oldest FreshestRing
// (the product's semantics: a slow stage sees the newest frame; the evicted buffer goes back to the pool).
#include <cstdint>
#include <memory>
#include <vector>

#include "base/pool.hpp"
#include "bench/transport/link.hpp"
#include "ipc/freshest_ring.hpp"

namespace rangesift::bench {

using RingToken = std::uint32_t;
using Ring = ipc::FreshestRing<RingToken>;

class RingInbox final : public Inbox {
 public:
  RingInbox(FramePool& pool, Ring& ring) : pool_(pool), ring_(ring) {}
  const std::byte* receive(Nanos timeout_ns) override;
  void release() override;

 private:
  FramePool& pool_;
  Ring& ring_;
  std::int64_t held_ = -1;
};

// Fans one buffer out to every ring (experiment 2) by taking one pool reference per extra destination.
class RingOutbox final : public Outbox {
 public:
  RingOutbox(FramePool& pool, std::vector<Ring*> rings) : pool_(pool), rings_(std::move(rings)) {}
  std::byte* loan() override;
  std::uint32_t send() override;

 private:
  FramePool& pool_;
  std::vector<Ring*> rings_;
  std::int64_t loaned_ = -1;
};

}  // namespace rangesift::bench
