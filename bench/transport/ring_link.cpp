#include "bench/transport/ring_link.hpp"

namespace rangesift::bench {

const std::byte* RingInbox::receive(Nanos timeout_ns) {
  const auto token = ring_.pop_wait(timeout_ns);
  if (!token) return nullptr;
  held_ = *token;
  return pool_.data(*token).data();
}

void RingInbox::release() {
  if (held_ >= 0) pool_.release(static_cast<FramePool::Index>(held_));
  held_ = -1;
}

std::byte* RingOutbox::loan() {
  const auto i = pool_.acquire();
  if (!i) return nullptr;
  loaned_ = *i;
  return pool_.data(*i).data();
}

std::uint32_t RingOutbox::send() {
  const auto index = static_cast<FramePool::Index>(loaned_);
  loaned_ = -1;
  for (std::size_t k = 1; k < rings_.size(); ++k) pool_.retain(index);
  std::uint32_t evicted = 0;
  for (Ring* ring : rings_) {
    // The evicted token is an older frame the next stage never saw: that is this hop's drop.
    if (auto old = ring->push(index).evicted) {
      pool_.release(*old);
      ++evicted;
    }
  }
  return evicted;
}

}  // namespace rangesift::bench
