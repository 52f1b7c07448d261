// Ring hop latency and throughput between two pinned threads, side by side with the reference every
// textbook queue is measured against: a std::mutex + std::condition_variable deque.
//
//   bench_ring [--smoke] [--samples N] [--period-ms P] [--window-us W] [--fifo PRIO] [--markdown]
//
// Latency: the producer stamps CLOCK_MONOTONIC, copies the payload (16-byte handle or a 320x240 RGB frame,
// 230 KB, into a pool buffer), pushes; the consumer stamps on receipt. One item in flight at a time, so the
// figure is the hop, not queueing. Two cadences: back-to-back ("asap", the consumer may still be awake) and
// 50 fps (the consumer sleeps on its futex between frames: the wake-up dominates). Throughput: items/s
// streamed back-to-back with 16-byte handles. The "+ anticipation" rows let the consumer learn the cadence and
// poll for W µs around each expected arrival instead of sleeping through it (ArrivalAnticipator).
#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.hpp"
#include "base/perf_counter.hpp"
#include "base/pool.hpp"
#include "base/thread.hpp"
#include "ipc/freshest_ring.hpp"
#include "ipc/spsc_ring.hpp"

namespace rs = rangesift;

namespace {

struct Handle16 {
  std::uint32_t index;
  std::uint32_t camera;
  rs::Nanos t_sent;
};
static_assert(sizeof(Handle16) == 16);

struct Token8 {
  std::uint32_t index;
  std::uint32_t seq;
};

// The reference: a mutex/condvar queue.
template <class T>
class MutexQueue {
 public:
  void push(T v) {
    {
      std::lock_guard lock(m_);
      q_.push_back(v);
    }
    cv_.notify_one();
  }
  std::optional<T> pop_wait(rs::Nanos timeout) {
    std::unique_lock lock(m_);
    if (!cv_.wait_for(lock, std::chrono::nanoseconds(timeout), [&] { return !q_.empty(); })) return std::nullopt;
    T v = q_.front();
    q_.pop_front();
    return v;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> q_;
};

constexpr std::size_t kFrameBytes = 320 * 240 * 3;

struct Case {
  std::string queue;
  std::string payload;
  std::string cadence;
  rs::Percentiles lat;
  double cpu_ms_per_item = 0;  // producer + consumer thread CPU per item
};

struct Options {
  int samples = 2000;
  int slow_samples = 300;  // at 50 fps: 300 samples = 6 s per case
  double period_ms = 20.0;
  double window_us = 200.0;  // anticipation window of the "+ anticipation" rows
  int fifo = 0;              // SCHED_FIFO priority of both threads (as the daemon runs on a robot); 0 = SCHED_OTHER
  bool markdown = false;
};

// A new thread inherits its creator's CPU mask and policy: under SCHED_FIFO on the producer's core it would never
// run while the producer spins. Let it move to its own core first (yield hands the core over at equal priority).
void wait_until_placed(const std::atomic<bool>& placed) {
  while (!placed.load()) std::this_thread::yield();
}

// Runs one latency case. push(t_sent, index) and pop(timeout) -> optional<t_sent, index> wrap each queue.
template <class Push, class Pop>
Case run_latency(const std::string& queue, bool big, rs::Nanos period, int samples, Push push, Pop pop) {
  rs::FramePool pool("bench", 4, kFrameBytes);
  std::vector<std::byte> source(kFrameBytes, std::byte{7});
  std::vector<rs::Nanos> lat(static_cast<std::size_t>(samples));
  std::atomic<int> received{0};
  rs::Nanos consumer_cpu = 0;
  std::atomic<bool> placed{false};
  std::thread consumer([&] {
    (void)rs::pin_current_thread({1});
    placed.store(true);
    const rs::Nanos c0 = rs::thread_cpu_ns();
    for (int i = 0; i < samples; ++i) {
      auto item = pop(5'000'000'000);
      if (!item) break;
      const rs::Nanos now = rs::monotonic_ns();
      lat[static_cast<std::size_t>(i)] = now - item->first;
      if (big) {  // touch the frame like a stage would read it
        volatile std::byte b = pool.data(item->second)[kFrameBytes - 1];
        (void)b;
      }
      pool.release(item->second);
      received.store(i + 1, std::memory_order_release);
    }
    consumer_cpu = rs::thread_cpu_ns() - c0;
  });
  wait_until_placed(placed);
  (void)rs::pin_current_thread({0});
  const rs::Nanos p0 = rs::thread_cpu_ns();
  rs::Nanos next = rs::monotonic_ns();
  for (int i = 0; i < samples; ++i) {
    if (period > 0) {
      next += period;
      rs::sleep_until_ns(next);
    }
    const rs::Nanos t = rs::monotonic_ns();
    auto idx = pool.acquire();
    if (big) std::memcpy(pool.data(*idx).data(), source.data(), kFrameBytes);
    push(t, *idx);
    while (received.load(std::memory_order_acquire) <= i) {  // one in flight
      if (period > 0) std::this_thread::yield();
    }
  }
  const rs::Nanos producer_cpu = rs::thread_cpu_ns() - p0;
  consumer.join();
  Case c{queue, big ? "230 KB frame copy" : "16-byte handle", period > 0 ? "50 fps" : "asap", {}, 0};
  c.lat = rs::percentiles(lat.data(), static_cast<std::uint32_t>(samples));
  // At asap the producer spins on the ack, which is the harness, not the queue: report consumer CPU only there.
  c.cpu_ms_per_item = rs::ns_to_ms(consumer_cpu + (period > 0 ? producer_cpu : 0)) / samples;
  return c;
}

constexpr std::size_t kCasesPerGroup = 5;  // the four ring variants, then the reference

// The consumer's anticipation is set before its thread starts (thread creation orders it).
Case run_spsc(const std::string& name, bool big, rs::Nanos period, int n, rs::Nanos window) {
  rs::ipc::SpscRing<Handle16> ring(4);
  ring.anticipate(window);
  return run_latency(
      name, big, period, n,
      [&](rs::Nanos t, std::uint32_t idx) {
        (void)ring.try_push(Handle16{idx, 0, t});
      },
      [&](rs::Nanos to) -> std::optional<std::pair<rs::Nanos, std::uint32_t>> {
        auto v = ring.pop_wait(to);
        if (!v) return std::nullopt;
        return std::pair{v->t_sent, v->index};
      });
}

// Tokens are 8 bytes; the send time travels in a side array indexed by buffer (as FrameMeta does).
Case run_freshest(const std::string& name, bool big, rs::Nanos period, int n, rs::Nanos window) {
  rs::ipc::FreshestRing<Token8> ring(4);
  ring.anticipate(window);
  std::array<std::atomic<rs::Nanos>, 4> sent{};
  return run_latency(
      name, big, period, n,
      [&](rs::Nanos t, std::uint32_t idx) {
        sent[idx].store(t, std::memory_order_relaxed);
        (void)ring.push(Token8{idx, 0});
      },
      [&](rs::Nanos to) -> std::optional<std::pair<rs::Nanos, std::uint32_t>> {
        auto v = ring.pop_wait(to);
        if (!v) return std::nullopt;
        return std::pair{sent[v->index].load(std::memory_order_relaxed), v->index};
      });
}

template <class Push, class Pop>
double run_throughput(std::uint64_t items, Push push, Pop pop) {
  std::atomic<bool> placed{false};
  std::thread consumer([&] {
    (void)rs::pin_current_thread({1});
    placed.store(true);
    for (std::uint64_t i = 0; i < items;) {
      if (pop(1'000'000'000)) ++i;
    }
  });
  wait_until_placed(placed);
  (void)rs::pin_current_thread({0});
  const rs::Nanos t0 = rs::monotonic_ns();
  for (std::uint64_t i = 0; i < items;) {
    if (push(i)) ++i;
  }
  consumer.join();
  return static_cast<double>(items) / (static_cast<double>(rs::monotonic_ns() - t0) / 1e9);
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") {
      opt.samples = 200;
      opt.slow_samples = 20;
    } else if (a == "--samples" && i + 1 < argc) {
      opt.samples = std::stoi(argv[++i]);
      opt.slow_samples = std::max(10, opt.samples / 10);
    } else if (a == "--period-ms" && i + 1 < argc) {
      opt.period_ms = std::stod(argv[++i]);
    } else if (a == "--window-us" && i + 1 < argc) {
      opt.window_us = std::stod(argv[++i]);
    } else if (a == "--fifo" && i + 1 < argc) {
      opt.fifo = std::stoi(argv[++i]);
    } else if (a == "--markdown") {
      opt.markdown = true;
    } else {
      std::fprintf(
          stderr,
          "usage: bench_ring [--smoke] [--samples N] [--period-ms P] [--window-us W] [--fifo PRIO] [--markdown]\n");
      return 2;
    }
  }
  // Threads inherit the creator's policy: both ends of every case run SCHED_FIFO, as stages do on a robot.
  if (opt.fifo > 0) {
    if (auto st = rs::set_current_thread_fifo(opt.fifo); !st) {
      std::fprintf(stderr, "bench_ring: --fifo %d: %s\n", opt.fifo, st.error().message().c_str());
      return 1;
    }
  }
  std::vector<Case> cases;
  const rs::Nanos period = rs::ms_to_ns(opt.period_ms);
  const auto window = static_cast<rs::Nanos>(opt.window_us * 1e3);
  const std::string with_window = " + anticipation " + std::to_string(static_cast<int>(opt.window_us)) + " µs";
  for (const bool big : {false, true}) {
    for (const rs::Nanos p : {rs::Nanos{0}, period}) {
      const int n = p > 0 ? opt.slow_samples : opt.samples;
      cases.push_back(run_spsc("SpscRing (lossless)", big, p, n, 0));
      cases.push_back(run_freshest("FreshestRing (drop-oldest)", big, p, n, 0));
      cases.push_back(run_spsc("SpscRing" + with_window, big, p, n, window));
      cases.push_back(run_freshest("FreshestRing" + with_window, big, p, n, window));
      MutexQueue<Handle16> q;
      cases.push_back(run_latency(
          "mutex+condvar deque (reference)", big, p, n,
          [&](rs::Nanos t, std::uint32_t idx) {
            q.push(Handle16{idx, 0, t});
          },
          [&](rs::Nanos to) -> std::optional<std::pair<rs::Nanos, std::uint32_t>> {
            auto v = q.pop_wait(to);
            if (!v) return std::nullopt;
            return std::pair{v->t_sent, v->index};
          }));
    }
  }

  const std::uint64_t items = opt.samples * 500ull;
  rs::ipc::SpscRing<Handle16> tring(1024);
  const double ring_tput = run_throughput(
      items,
      [&](std::uint64_t i) {
        return tring.try_push(Handle16{static_cast<std::uint32_t>(i), 0, 0});
      },
      [&](rs::Nanos to) { return tring.pop_wait(to).has_value(); });
  MutexQueue<Handle16> tq;
  const double mutex_tput = run_throughput(
      items,
      [&](std::uint64_t i) {
        tq.push(Handle16{static_cast<std::uint32_t>(i), 0, 0});
        return true;
      },
      [&](rs::Nanos to) { return tq.pop_wait(to).has_value(); });

  std::printf("| queue | payload | cadence | p50 µs | p99 µs | max µs | CPU ms/item | p50 vs reference |\n");
  std::printf("|---|---|---|---:|---:|---:|---:|---:|\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const Case& ref = cases[i - i % kCasesPerGroup + kCasesPerGroup - 1];
    std::printf("| %s | %s | %s | %.1f | %.1f | %.1f | %.3f | %.2fx |\n", c.queue.c_str(), c.payload.c_str(),
                c.cadence.c_str(), rs::ns_to_us(c.lat.p50), rs::ns_to_us(c.lat.p99), rs::ns_to_us(c.lat.max),
                c.cpu_ms_per_item,
                static_cast<double>(ref.lat.p50) / static_cast<double>(std::max<rs::Nanos>(1, c.lat.p50)));
  }
  std::printf(
      "\nthroughput, 16-byte handles back-to-back: SpscRing %.2f M items/s, mutex+condvar %.2f M items/s (%.1fx)\n",
      ring_tput / 1e6, mutex_tput / 1e6, ring_tput / mutex_tput);
  return 0;
}
