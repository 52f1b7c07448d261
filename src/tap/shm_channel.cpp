#include "tap/shm_channel.hpp"

#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <cstring>
#include <ctime>
#include <new>
#include <utility>

#include "base/posix.hpp"

namespace rangesift::tap::shm {
namespace {

constexpr std::size_t align64(std::size_t n) { return (n + 63) & ~std::size_t{63}; }
constexpr std::size_t slot_stride(std::uint32_t slot_bytes) { return align64(sizeof(SlotHeader) + slot_bytes); }

// Not FUTEX_PRIVATE: the word is shared by two processes.
long futex(std::atomic<std::uint32_t>* addr, int op, std::uint32_t val, const timespec* timeout) noexcept {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(addr), op, val, timeout, nullptr, 0);
}

}  // namespace

Result<Region> Region::create(const Layout& layout) {
  std::size_t total = align64(sizeof(RegionHeader));
  std::uint64_t offsets[kChannels] = {};
  for (std::size_t c = 0; c < kChannels; ++c) {
    if (layout.slots[c] == 0) return fail(Errc::invalid_argument, "tap channel: zero slots");
    offsets[c] = total;
    total += static_cast<std::size_t>(layout.slots[c]) * slot_stride(layout.slot_bytes[c]);
  }
  auto fd = posix_call("memfd_create(rangesift-taps)", [] { return ::memfd_create("rangesift-taps", MFD_CLOEXEC); });
  if (!fd) return std::unexpected(fd.error());
  Region r;
  r.fd_ = *fd;
  if (auto st = posix_call("ftruncate(rangesift-taps)", [&] { return ::ftruncate(r.fd_, static_cast<off_t>(total)); });
      !st) {
    return std::unexpected(st.error());
  }
  void* p = ::mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, r.fd_, 0);
  if (p == MAP_FAILED) return fail(Errc::io, "mmap(rangesift-taps)", errno);
  r.base_ = p;
  r.bytes_ = total;
  auto* h = new (p) RegionHeader{};
  h->total_bytes = total;
  for (std::size_t c = 0; c < kChannels; ++c) {
    h->channels[c].slot_offset = offsets[c];
    h->channels[c].slots = layout.slots[c];
    h->channels[c].slot_bytes = layout.slot_bytes[c];
  }
  return r;
}

Result<Region> Region::map(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail(Errc::io, "fstat(tap region fd " + std::to_string(fd) + ")", errno);
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size < sizeof(RegionHeader)) return fail(Errc::bad_input, "tap region: too small");
  void* p = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) return fail(Errc::io, "mmap(tap region)", errno);
  Region r;
  r.base_ = p;
  r.bytes_ = size;
  r.fd_ = fd;
  const auto& h = r.header();
  if (h.magic != kMagic || h.version != kVersion || h.total_bytes != size) {
    return fail(Errc::bad_input, "tap region: wrong magic, version or size (daemon and helper from different builds?)");
  }
  for (const auto& ch : h.channels) {
    if (ch.slots == 0 || ch.slot_offset + ch.slots * slot_stride(ch.slot_bytes) > size) {
      return fail(Errc::bad_input, "tap region: channel outside the region");
    }
  }
  return r;
}

Region::Region(Region&& o) noexcept
    : base_(std::exchange(o.base_, nullptr)), bytes_(std::exchange(o.bytes_, 0)), fd_(std::exchange(o.fd_, -1)) {}

Region& Region::operator=(Region&& o) noexcept {
  if (this != &o) {
    this->~Region();
    base_ = std::exchange(o.base_, nullptr);
    bytes_ = std::exchange(o.bytes_, 0);
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

Region::~Region() {
  if (base_ != nullptr) ::munmap(base_, bytes_);
  if (fd_ >= 0) ::close(fd_);
  base_ = nullptr;
  fd_ = -1;
}

std::byte* Region::slot(const ChannelState& ch, std::uint64_t i) const noexcept {
  return static_cast<std::byte*>(base_) + ch.slot_offset + (i % ch.slots) * slot_stride(ch.slot_bytes);
}

std::byte* Region::try_begin(Channel c, std::size_t bytes) const noexcept {
  auto& ch = channel(c);
  if (bytes > ch.slot_bytes) return nullptr;
  const auto head = ch.head.load(std::memory_order_relaxed);
  if (head - ch.tail.load(std::memory_order_acquire) >= ch.slots) return nullptr;
  return slot(ch, head) + sizeof(SlotHeader);
}

void Region::commit(Channel c, std::size_t bytes) const noexcept {
  auto& ch = channel(c);
  const auto head = ch.head.load(std::memory_order_relaxed);
  const SlotHeader sh{static_cast<std::uint32_t>(bytes), 0};
  std::memcpy(slot(ch, head), &sh, sizeof sh);
  ch.head.store(head + 1, std::memory_order_release);
  ring();
}

std::span<const std::byte> Region::peek(Channel c) const noexcept {
  auto& ch = channel(c);
  const auto tail = ch.tail.load(std::memory_order_relaxed);
  if (ch.head.load(std::memory_order_acquire) == tail) return {};
  const std::byte* s = slot(ch, tail);
  SlotHeader sh;
  std::memcpy(&sh, s, sizeof sh);
  // A producer from another build could write nonsense: never read past the slot.
  return {s + sizeof(SlotHeader), std::min<std::size_t>(sh.bytes, ch.slot_bytes)};
}

void Region::pop(Channel c) const noexcept {
  auto& ch = channel(c);
  ch.tail.store(ch.tail.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}

void Region::skip_all(Channel c) const noexcept {
  auto& ch = channel(c);
  ch.tail.store(ch.head.load(std::memory_order_acquire), std::memory_order_release);
}

std::uint32_t Region::doorbell() const noexcept { return header().doorbell.load(std::memory_order_seq_cst); }

void Region::ring() const noexcept {
  // seq_cst on both words, both sides (Dekker): the helper either sees the new value or is seen sleeping.
  auto& h = header();
  h.doorbell.fetch_add(1, std::memory_order_seq_cst);
  if (h.sleeping.load(std::memory_order_seq_cst) != 0) futex(&h.doorbell, FUTEX_WAKE, INT_MAX, nullptr);
}

void Region::wait(std::uint32_t seen, Nanos timeout_ns) const noexcept {
  auto& h = header();
  h.sleeping.store(1, std::memory_order_seq_cst);
  if (h.doorbell.load(std::memory_order_seq_cst) == seen && timeout_ns > 0) {
    const timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000), static_cast<long>(timeout_ns % 1'000'000'000)};
    futex(&h.doorbell, FUTEX_WAIT, seen, &ts);  // sleeps only while the word still equals `seen`
  }
  h.sleeping.store(0, std::memory_order_seq_cst);
}

}  // namespace rangesift::tap::shm
