#pragma once
// One direction of the userspace delay line (tests/support/delay_line/README.md): a bounded FIFO of Ethernet frames,
// each released `delay` (+ uniform jitter) after it arrived, never before the frame ahead of it (order is kept, as a
// netem qdisc without reordering does), each frame lost with probability `loss` (a seeded Bernoulli draw, so a run is
// repeatable). Slots are allocated once; pushing and popping copy into / out of them and allocate nothing.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <vector>

namespace rangesift::delay_line {

using Nanos = std::int64_t;

struct Shaping {
  Nanos delay = 0;
  Nanos jitter = 0;   // uniform in [-jitter, +jitter], clamped at no delay
  double loss = 0.0;  // probability in [0, 1]
};

struct Counters {
  std::uint64_t forwarded = 0;  // released and written out (counted by the caller via forwarded())
  std::uint64_t lost = 0;       // Bernoulli loss
  std::uint64_t dropped = 0;    // queue full, frame too large, or the far end refused the write
};

enum class Push { queued, lost, dropped };

class DelayQueue {
 public:
  static constexpr std::size_t kMaxFrame = 2048;  // a 1500-byte MTU frame with room for VLAN tags

  DelayQueue(std::size_t capacity, std::uint64_t seed)
      : slots_(std::max<std::size_t>(capacity, 1)), storage_(slots_.size() * kMaxFrame), rng_(seed) {}

  void set_shaping(const Shaping& s) { shaping_ = s; }
  [[nodiscard]] const Shaping& shaping() const { return shaping_; }

  Push push(std::span<const std::byte> frame, Nanos now) {
    if (frame.empty() || frame.size() > kMaxFrame || size_ == slots_.size()) {
      ++counters_.dropped;
      return Push::dropped;
    }
    if (shaping_.loss > 0 && std::bernoulli_distribution(shaping_.loss)(rng_)) {
      ++counters_.lost;
      return Push::lost;
    }
    Nanos d = shaping_.delay;
    if (shaping_.jitter > 0) d += std::uniform_int_distribution<Nanos>(-shaping_.jitter, shaping_.jitter)(rng_);
    // Never ahead of the frame before it: jitter stretches the gaps, it does not reorder.
    last_due_ = std::max(now + std::max<Nanos>(d, 0), last_due_);
    const std::size_t i = (head_ + size_) % slots_.size();
    std::memcpy(&storage_[i * kMaxFrame], frame.data(), frame.size());
    slots_[i] = Slot{last_due_, frame.size()};
    ++size_;
    return Push::queued;
  }

  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t size() const { return size_; }
  // Release time of the head frame; only if !empty().
  [[nodiscard]] Nanos next_due() const { return slots_[head_].due; }
  // The head frame if it is due at `now`, else an empty span. It stays valid until pop().
  [[nodiscard]] std::span<const std::byte> due(Nanos now) const {
    if (size_ == 0 || slots_[head_].due > now) return {};
    return {&storage_[head_ * kMaxFrame], slots_[head_].size};
  }
  void pop() {
    head_ = (head_ + 1) % slots_.size();
    --size_;
  }
  void forwarded() { ++counters_.forwarded; }
  void refused() { ++counters_.dropped; }
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  struct Slot {
    Nanos due = 0;
    std::size_t size = 0;
  };
  std::vector<Slot> slots_;
  std::vector<std::byte> storage_;
  std::size_t head_ = 0, size_ = 0;
  Nanos last_due_ = 0;
  Shaping shaping_;
  std::mt19937_64 rng_;
  Counters counters_;
};

}  // namespace rangesift::delay_line
