#include "bench/transport/board.hpp"

#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <new>
#include <stdexcept>

namespace rangesift::bench {

SharedBoard::SharedBoard(std::uint64_t latency_capacity)
    : bytes_(sizeof(Board) + kMaxReceivers * latency_capacity * sizeof(Nanos)) {
  void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::runtime_error("mmap(shared board) failed");
  board_ = new (p) Board;
  board_->latency_capacity = latency_capacity;
}

SharedBoard::~SharedBoard() {
  board_->~Board();
  ::munmap(board_, bytes_);
}

std::span<Nanos> SharedBoard::latencies(int receiver) noexcept {
  auto* base = reinterpret_cast<Nanos*>(reinterpret_cast<std::byte*>(board_) + sizeof(Board));
  return {base + static_cast<std::size_t>(receiver) * board_->latency_capacity, board_->latency_capacity};
}

void futex_wake_all(std::atomic<std::uint32_t>& word) noexcept {
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE, 0x7fffffff, nullptr, nullptr, 0);
}

void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t seen, Nanos timeout_ns) noexcept {
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000), static_cast<long>(timeout_ns % 1'000'000'000)};
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT, seen, &ts, nullptr, 0);
}

Nanos rusage_cpu_ns(bool whole_process) noexcept {
  rusage u{};
  ::getrusage(whole_process ? RUSAGE_SELF : RUSAGE_THREAD, &u);
  auto ns = [](const timeval& t) { return Nanos{t.tv_sec} * 1'000'000'000 + Nanos{t.tv_usec} * 1'000; };
  return ns(u.ru_utime) + ns(u.ru_stime);
}

}  // namespace rangesift::bench
