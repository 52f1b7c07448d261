#pragma once
// The daemon's side of the taps talks to its publisher helper process (rangesift-tap-publisher) through one
// shared-memory region (a memfd the helper inherits as a file descriptor): four single-producer/single-consumer
// rings of fixed-size slots, one per service, plus a futex doorbell. Each slot holds one finished wire sample
// (tap_wire.hpp); the helper only loans a chunk of that size, copies the slot in and publishes it.
//
// Why a helper: iceoryx 2.0 registers a process with RouDi once for its lifetime (PoshRuntime::initRuntime), so
// after RouDi was restarted a process can only publish again by being a new process. The helper is that
// process: when RouDi goes away it exits, and the daemon starts a new one once RouDi is back.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "base/clock.hpp"
#include "base/error.hpp"

namespace rangesift::tap::shm {

enum class Channel : std::uint32_t { fused = 0, raw = 1, segments = 2, results = 3 };
inline constexpr std::size_t kChannels = 4;
inline constexpr const char* kChannelEvent[kChannels] = {"fused", "raw", "segments", "results"};

inline constexpr std::uint32_t kMagic = 0x70617452;  // "Rtap"
inline constexpr std::uint32_t kVersion = 1;

static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::uint32_t>::is_always_lock_free,
              "the rings live in memory shared by two processes: their atomics must be lock-free");

struct alignas(64) ChannelState {
  std::atomic<std::uint64_t> head{0};  // producer: slots written
  char pad0[56];
  std::atomic<std::uint64_t> tail{0};  // consumer: slots published (or dropped)
  char pad1[56];
  std::uint64_t slot_offset = 0;  // from the region's start; fixed at creation
  std::uint32_t slots = 0;
  std::uint32_t slot_bytes = 0;  // payload capacity of one slot
  // Written by the helper.
  std::atomic<std::uint32_t> subscribers{0};  // 1 while the service has a subscriber: the daemon skips work else
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> loan_failed{0};
};

struct RegionHeader {
  std::uint32_t magic = kMagic;
  std::uint32_t version = kVersion;
  std::uint64_t total_bytes = 0;
  std::atomic<std::uint32_t> doorbell{0};  // futex word: producers bump it, the helper sleeps on it
  std::atomic<std::uint32_t> sleeping{0};
  std::atomic<std::uint32_t> ready{0};  // helper: registered with RouDi, publishers made
  std::atomic<std::uint32_t> helper_pid{0};
  ChannelState channels[kChannels];
};

struct SlotHeader {
  std::uint32_t bytes = 0;
  std::uint32_t reserved = 0;
};

// One mapping of the region (the daemon creates it, the helper maps the inherited descriptor).
class Region {
 public:
  struct Layout {
    std::uint32_t slots[kChannels] = {2, 2, 64, 8};
    std::uint32_t slot_bytes[kChannels] = {0, 0, 0, 0};
  };
  // A new memfd-backed region (pages are only allocated where slots are written).
  static Result<Region> create(const Layout& layout);
  // Maps an inherited descriptor and checks the header.
  static Result<Region> map(int fd);

  Region() = default;
  Region(Region&& o) noexcept;
  Region& operator=(Region&& o) noexcept;
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  ~Region();

  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] RegionHeader& header() const noexcept { return *static_cast<RegionHeader*>(base_); }
  [[nodiscard]] ChannelState& channel(Channel c) const noexcept {
    return header().channels[static_cast<std::size_t>(c)];
  }

  // Producer (one thread at a time per channel): a slot for `bytes`, or null if the ring is full or the
  // sample does not fit a slot. commit() makes it visible and rings the doorbell.
  [[nodiscard]] std::byte* try_begin(Channel c, std::size_t bytes) const noexcept;
  void commit(Channel c, std::size_t bytes) const noexcept;

  // Consumer (the helper): the oldest written slot, then pop() it.
  [[nodiscard]] std::span<const std::byte> peek(Channel c) const noexcept;
  void pop(Channel c) const noexcept;
  // Consumer: drops whatever an earlier helper left behind.
  void skip_all(Channel c) const noexcept;

  [[nodiscard]] std::uint32_t doorbell() const noexcept;
  void ring() const noexcept;
  // Consumer: sleeps until the doorbell moved past `seen` or the timeout passed.
  void wait(std::uint32_t seen, Nanos timeout_ns) const noexcept;

 private:
  [[nodiscard]] std::byte* slot(const ChannelState& ch, std::uint64_t i) const noexcept;
  void* base_ = nullptr;
  std::size_t bytes_ = 0;
  int fd_ = -1;
};

}  // namespace rangesift::tap::shm
