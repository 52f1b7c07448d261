#pragma once
// The consumer's blocking pop, shared by both rings: try, then sleep on the ring's futex until the producer
// publishes or the timeout expires; with an enabled ArrivalAnticipator, poll instead of sleeping around the
// moment the next item is due.
#include <algorithm>
#include <cstdint>
#include <optional>

#include "base/clock.hpp"
#include "ipc/arrival_anticipator.hpp"
#include "ipc/wake_signal.hpp"

namespace rangesift::ipc {

namespace detail {
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}
}  // namespace detail

template <class TryPop>
auto pop_wait(WakeSignal& signal, ArrivalAnticipator& anticipator, Nanos timeout_ns, int spin, TryPop try_pop) noexcept
    -> decltype(try_pop()) {
  for (int i = 0; i < spin; ++i) {
    if (auto v = try_pop()) return v;
  }
  Nanos now = monotonic_ns();
  const Nanos deadline = now + timeout_ns;
  bool waited = false;
  for (;;) {
    const std::uint32_t epoch = signal.epoch();
    if (auto v = try_pop()) {
      if (waited) anticipator.on_arrival(monotonic_ns());
      return v;
    }
    now = monotonic_ns();
    if (now >= deadline) return try_pop();
    waited = true;
    const Nanos from = anticipator.spin_from(now);
    if (from > now) {
      // Sleep until the item comes or the spin window opens (kNever: plain futex wait until the deadline).
      if (!signal.wait(epoch, std::min(deadline, from) - now) && from >= deadline) return try_pop();
      continue;
    }
    const Nanos until = std::min(deadline, anticipator.spin_until(from));
    while (signal.epoch() == epoch && monotonic_ns() < until) detail::cpu_relax();
    // Either an item came (the epoch moved) or the window passed empty and spin_from() now points at the next.
  }
}

}  // namespace rangesift::ipc
