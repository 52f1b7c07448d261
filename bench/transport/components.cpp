#include "bench/transport/components.hpp"

#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/transport/wire.hpp"

namespace rangesift::bench {
namespace {

constexpr Nanos kPollNs = 50'000'000;

void stamp(std::byte* message) {
  WireHeader* h = header_of(message);
  if (h->stamps < kMaxStamps) h->t_stage_ns[h->stamps++] = monotonic_ns();
}

}  // namespace

const std::vector<std::byte>& test_image() {
  static const std::vector<std::byte> image = [] {
    std::vector<std::byte> img(kPixelBytes);
    cv::Mat m(kHeight, kWidth, CV_8UC3, img.data());
    cv::RNG rng(20260101);  // fixed seed: every run blurs the same picture
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return img;
  }();
  return image;
}

void blur_ops(const std::byte* src, std::byte* dst, std::byte* scratch, int ops) {
  const cv::Size kernel(5, 5);
  cv::Mat in(kHeight, kWidth, CV_8UC3, const_cast<std::byte*>(src));
  cv::Mat out(kHeight, kWidth, CV_8UC3, dst);
  cv::Mat tmp(kHeight, kWidth, CV_8UC3, scratch);
  cv::Mat cur = in;
  for (int i = 0; i < ops; ++i) {
    // The last operator writes dst; the ones before alternate so no operator reads what it writes.
    cv::Mat& target = ((ops - 1 - i) % 2 == 0) ? out : tmp;
    cv::blur(cur, target, kernel);
    cur = target;
  }
}

void run_producer(Outbox& out, Board& board, const ProducerConfig& config, int slot, bool whole_process) {
  const auto& image = test_image();
  // CPU from here on: process start-up (iceoryx maps its segments, sockets, page faults) is not the transport's cost.
  const Nanos cpu0 = rusage_cpu_ns(whole_process);
  const Nanos period = static_cast<Nanos>(1e9 / config.fps);
  const Nanos t0 = monotonic_ns();
  board.t_first_ns.store(t0);
  for (std::uint64_t seq = 0; seq < config.frames; ++seq) {
    if (!config.synchronous) sleep_until_ns(t0 + static_cast<Nanos>(seq) * period);
    std::byte* m = out.loan();
    if (m == nullptr) {
      board.producer_drops.fetch_add(1);
      continue;
    }
    WireHeader h;
    h.seq = seq;
    h.t_produce_ns = monotonic_ns();
    std::memcpy(m, &h, sizeof h);
    std::memcpy(pixels_of(m), image.data(), kPixelBytes);
    board.produced.fetch_add(1);
    board.components[slot].drops_out.fetch_add(out.send());
    board.components[slot].frames_out.fetch_add(1);
    if (config.synchronous) {
      const auto want = static_cast<std::uint32_t>(seq + 1);
      const Nanos deadline = monotonic_ns() + 200'000'000;  // a lost frame (UDP) must not hang the run
      for (std::uint32_t a = board.ack.load(); a < want && monotonic_ns() < deadline; a = board.ack.load()) {
        futex_wait(board.ack, a, 10'000'000);
      }
    }
  }
  board.t_last_ns.store(monotonic_ns());
  board.components[slot].cpu_ns.store(rusage_cpu_ns(whole_process) - cpu0);
  sleep_until_ns(monotonic_ns() + config.drain_ns);
  board.stop.store(1);
}

void run_blur(Inbox& in, Outbox& out, int ops, Board& board, int slot, bool whole_process) {
  std::vector<std::byte> scratch(kPixelBytes);
  ComponentSlot& me = board.components[slot];
  const Nanos cpu0 = rusage_cpu_ns(whole_process);
  while (board.stop.load(std::memory_order_relaxed) == 0) {
    const std::byte* m = in.receive(kPollNs);
    if (m == nullptr) continue;
    me.frames_in.fetch_add(1, std::memory_order_relaxed);
    std::byte* o = out.loan();
    if (o == nullptr) {
      in.release();
      me.drops_out.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    std::memcpy(o, m, kHeaderBytes);
    stamp(o);
    blur_ops(pixels_of(m), pixels_of(o), scratch.data(), ops);
    in.release();
    me.drops_out.fetch_add(out.send(), std::memory_order_relaxed);
    me.frames_out.fetch_add(1, std::memory_order_relaxed);
  }
  me.cpu_ns.store(rusage_cpu_ns(whole_process) - cpu0);
}

void run_receiver(Inbox& in, Board& board, int receiver, std::span<Nanos> latencies, bool synchronous, int slot,
                  bool whole_process) {
  ReceiverSlot& rx = board.receivers[receiver];
  const Nanos cpu0 = rusage_cpu_ns(whole_process);
  while (board.stop.load(std::memory_order_relaxed) == 0) {
    const std::byte* m = in.receive(kPollNs);
    if (m == nullptr) continue;
    const Nanos now = monotonic_ns();
    const WireHeader* h = header_of(m);
    if (h->magic == kMagic) {
      const std::uint64_t n = rx.samples.load(std::memory_order_relaxed);
      if (n < latencies.size()) {
        latencies[n] = now - h->t_produce_ns;
        rx.samples.store(n + 1, std::memory_order_relaxed);
      }
      rx.received.fetch_add(1, std::memory_order_relaxed);
      if (synchronous) {
        board.ack.store(static_cast<std::uint32_t>(h->seq + 1));
        futex_wake_all(board.ack);
      }
    }
    in.release();
  }
  board.components[slot].cpu_ns.store(rusage_cpu_ns(whole_process) - cpu0);
}

}  // namespace rangesift::bench
