// bench_tap: what a tap costs the pipeline, and the hop latency to a consumer, at 320x240 and 1296x964, 50 fps.
//   fusion-thread work per frame for the fused tap hook, same run: no tap (the no-op TapSink) against the
//     iceoryx tap (TapSink::on_fused: hands the pooled pair to the tap's thread) without and with a consumer,
//     and a plain memcpy of the pair (what a copy on the fusion thread would cost; reference);
//   capture-thread work per frame for the raw-frame hook with a raw subscriber: copying the frame on the calling
//     thread (TapSink::on_raw_copy, before) against handing the pooled frame to the tap's thread (on_raw, now);
//   hop latency: the tap thread has written the sample -> a consumer process has it (one host's CLOCK_MONOTONIC):
//     the daemon thread's copy into the region, the publisher helper's copy into the loan, iceoryx delivery.
// Needs RouDi: uses a running one, else starts iox-roudi with config/roudi.toml (killed on every exit path).
//   bench_tap [--smoke]        (--smoke: a few frames, checks that it runs; exit 77 = skipped, RouDi unavailable)
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "base/perf_counter.hpp"
#include "base/pool.hpp"
#include "tap/iceoryx_tap.hpp"
#include "tap/tap_subscriber.hpp"

extern char** environ;
using namespace rangesift;

namespace {

constexpr int kSkipped = 77;  // CTest SKIP_RETURN_CODE

pid_t spawn(std::vector<std::string> argv, int* out_fd) {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  int fds[2] = {-1, -1};
  if (out_fd != nullptr && pipe2(fds, O_CLOEXEC) == 0) {
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  } else {
    // RouDi: never on our stdout, or CTest would wait for it to close the pipe.
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  if (out_fd != nullptr) {
    close(fds[1]);
    *out_fd = fds[0];
  }
  return pid;
}

// Kills and reaps a child on every exit path.
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() { stop(); }
  void stop() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      pid = -1;
    }
  }
};

// One line from `fd` within `timeout_ns`; empty on timeout or end of output.
std::string read_line(int fd, Nanos timeout_ns) {
  std::string line;
  const Nanos end = monotonic_ns() + timeout_ns;
  while (monotonic_ns() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    char c = 0;
    if (read(fd, &c, 1) != 1) return {};
    if (c == '\n') return line;
    line.push_back(c);
  }
  return {};
}

Percentiles pct(std::vector<Nanos> v) {
  return v.empty() ? Percentiles{} : percentiles(v.data(), static_cast<std::uint32_t>(v.size()));
}

// Consumer mode: takes `count` fused samples (at most 60 s) and prints hop latency percentiles.
int consume(const std::string& instance, int count) {
  tap::SubscribeOptions o;
  o.instance = instance;
  o.runtime_name = "bench-tap-consumer-" + std::to_string(getpid());
  o.kinds = {tap::WireKind::fused, tap::WireKind::raw};  // raw: so the raw-frame hook has a subscriber to copy for
  auto sub = tap::TapSubscriber::create(o);
  if (!sub) return 1;
  std::vector<Nanos> hops;
  const Nanos give_up = monotonic_ns() + 60'000'000'000;
  std::printf("ready\n");
  std::fflush(stdout);
  Nanos last = 0;
  while (static_cast<int>(hops.size()) < count && monotonic_ns() < give_up) {
    (*sub)->wait(50'000'000);
    while ((*sub)->take(tap::WireKind::raw)) {
    }
    while (auto s = (*sub)->take(tap::WireKind::fused)) {
      const Nanos now = monotonic_ns();
      auto f = tap::decode_fused(s->bytes());
      if (f) hops.push_back(now - f->wire->header.t_publish_ns);
      last = now;
    }
    // The publisher drops when its thread falls behind (counted there): stop once the stream has ended.
    if (last != 0 && monotonic_ns() - last > 2'000'000'000) break;
  }
  const auto p = pct(hops);
  std::printf("hop %lld %lld %lld %zu\n", static_cast<long long>(p.p50), static_cast<long long>(p.p99),
              static_cast<long long>(p.max), hops.size());
  std::fflush(stdout);
  return 0;
}

struct Case {
  int w, h;
};

void fill(PooledBuffer& b, PixelFormat f, int w, int h, int bpp, std::uint64_t id) {
  auto& m = b.meta();
  m.format = f;
  m.width = w;
  m.height = h;
  m.stride = w * bpp;
  m.frame_id = id;
  m.t_capture_ns = monotonic_ns();
  auto d = b.data();
  for (std::size_t i = 0; i < static_cast<std::size_t>(w) * static_cast<std::size_t>(h * bpp); i += 4096) {
    d[i] = static_cast<std::byte>(id);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool smoke = argc > 1 && std::strcmp(argv[1], "--smoke") == 0;
  if (argc > 3 && std::strcmp(argv[1], "--consume") == 0) return consume(argv[2], std::atoi(argv[3]));

  ChildGuard roudi;
  if (!tap::roudi_present()) {
    unlink("/tmp/roudi");
    roudi.pid = spawn({"/usr/bin/iox-roudi", "-c", RANGESIFT_SOURCE_DIR "/config/roudi.toml", "-l", "error"}, nullptr);
    const Nanos end = monotonic_ns() + 10'000'000'000;
    while (monotonic_ns() < end && !tap::roudi_present()) {
      if (roudi.pid <= 0 || waitpid(roudi.pid, nullptr, WNOHANG) == roudi.pid) {
        roudi.pid = -1;
        break;  // RouDi exited (e.g. /dev/shm too small for config/roudi.toml)
      }
      usleep(50'000);
    }
    if (!tap::roudi_present()) {
      std::printf(
          "bench_tap: SKIPPED: iox-roudi -c config/roudi.toml did not start within 10 s (exited or not answering on "
          "/tmp/roudi: /dev/shm needs ~420 MiB; is another RouDi's shared memory in the way?): nothing measured\n");
      return kSkipped;
    }
  }
  const std::string instance = "bench-tap-" + std::to_string(getpid());
  tap::TapOptions o;
  o.instance = instance;
  o.roudi_config = RANGESIFT_SOURCE_DIR "/config/roudi.toml";
  o.max_fused_image_bytes = 1296 * 964 * 5;
  o.retry_ns = 50'000'000;
  auto sink = tap::IceoryxTapSink::create(o);
  if (!sink) {
    std::fprintf(stderr, "bench_tap: %s\n", sink.error().message().c_str());
    return 1;
  }
  for (int i = 0; i < 500 && !(*sink)->attached(); ++i) usleep(20'000);
  if (!(*sink)->attached()) {
    std::printf("bench_tap: the tap publisher did not attach to RouDi within 10 s\n");
    return 1;
  }
  tap::TapSink no_tap;
  const int frames = smoke ? 10 : 250;  // 5 s at 50 fps per phase
  std::printf("bench_tap: %d frames per phase at 50 fps%s\n", frames, smoke ? " (smoke)" : "");
  std::printf("%-10s %-34s %10s %10s %10s\n", "size", "fusion-thread work per frame", "p50 us", "p99 us", "max us");
  int status = 0;
  for (const Case c : {Case{320, 240}, Case{1296, 964}}) {
    FramePool pool("bench", 16, static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h) * 3);
    std::vector<std::byte> sink_copy(static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h) * 5);
    // Fusion-thread time of the fused hook: what TapBridge::on_pair_buffers adds to the fusion stage.
    auto phase = [&](const char* what, int mode) {
      std::vector<Nanos> cost;
      Nanos next = monotonic_ns();
      for (int i = 0; i < frames; ++i) {
        sleep_until_ns(next);
        next += 20'000'000;
        auto cb = PooledBuffer::acquire(pool);
        auto rb = PooledBuffer::acquire(pool);
        if (!cb || !rb) {
          std::printf("bench_tap: pool exhausted: the tap holds buffers too long\n");
          status = 1;
          continue;
        }
        fill(*cb, PixelFormat::bgr8, c.w, c.h, 3, static_cast<std::uint64_t>(i));
        fill(*rb, PixelFormat::range_u16, c.w, c.h, 2, static_cast<std::uint64_t>(i));
        const Nanos t0 = monotonic_ns();
        if (mode == 0) {
          no_tap.on_fused(cb->meta().frame_id, *cb, *rb);
        } else if (mode == 1) {
          std::memcpy(sink_copy.data(), cb->data().data(), static_cast<std::size_t>(c.w * c.h * 3));
          std::memcpy(sink_copy.data() + c.w * c.h * 3, rb->data().data(), static_cast<std::size_t>(c.w * c.h * 2));
        } else if (mode == 3) {
          (*sink)->on_raw_copy(0, cb->meta(), cb->data());
        } else if (mode == 4) {
          (*sink)->on_raw(0, *cb);
        } else {
          (*sink)->on_fused(cb->meta().frame_id, *cb, *rb);
        }
        cost.push_back(monotonic_ns() - t0);
      }
      const auto p = pct(cost);
      std::printf("%4dx%-5d %-34s %10.1f %10.1f %10.1f\n", c.w, c.h, what, ns_to_us(p.p50), ns_to_us(p.p99),
                  ns_to_us(p.max));
      return p;
    };
    const auto none = phase("no tap", 0);
    const auto ref = phase("memcpy of the pair (reference)", 1);
    const auto alone = phase("tap, no consumer", 2);
    int fd = -1;
    ChildGuard consumer;
    consumer.pid = spawn({"/proc/self/exe", "--consume", instance, std::to_string(frames - 5)}, &fd);
    if (consumer.pid <= 0 || read_line(fd, 30'000'000'000) != "ready") {
      std::printf("bench_tap: consumer did not start\n");
      status = 1;
      if (fd >= 0) close(fd);
      break;
    }
    // The subscription reaches the helper and its subscriber flag the sink (bounded).
    for (int i = 0; i < 100; ++i) usleep(10'000);
    // Capture-thread time of the raw-frame hook (colour frame, a raw subscriber present): copying it there (what
    // the capture threads did before) against handing the pooled frame to the tap's thread (TapBridge now).
    const auto raw_copy = phase("raw: copy on capture thread", 3);
    const auto raw_hand = phase("raw: hand-off to the tap thread", 4);
    const auto with = phase("tap, 1 consumer", 2);
    long long p50 = 0, p99 = 0, mx = 0;
    std::size_t n = 0;
    const auto line = read_line(fd, 30'000'000'000);
    if (std::sscanf(line.c_str(), "hop %lld %lld %lld %zu", &p50, &p99, &mx, &n) == 4 && n > 0) {
      std::printf("%4dx%-5d %-34s %10.1f %10.1f %10.1f   (%zu samples)\n", c.w, c.h, "hop latency to the consumer",
                  static_cast<double>(p50) / 1e3, static_cast<double>(p99) / 1e3, static_cast<double>(mx) / 1e3, n);
    } else {
      std::printf("bench_tap: no hop latency from the consumer ('%s')\n", line.c_str());
      status = 1;
    }
    std::printf(
        "%4dx%-5d p50 added to fusion by the tap: %.1f us (no consumer), %.1f us (1 consumer); memcpy %.1f us\n", c.w,
        c.h, ns_to_us(alone.p50 - none.p50), ns_to_us(with.p50 - none.p50), ns_to_us(ref.p50));
    std::printf("%4dx%-5d raw frame, capture-thread p50: %.1f us copying there, %.1f us handing off (%.1fx)\n", c.w,
                c.h, ns_to_us(raw_copy.p50), ns_to_us(raw_hand.p50),
                raw_hand.p50 > 0 ? static_cast<double>(raw_copy.p50) / static_cast<double>(raw_hand.p50) : 0.0);
    close(fd);
  }
  const auto st = (*sink)->stats();
  std::printf("published %llu, dropped %llu, loan failures %llu, too large %llu\n",
              static_cast<unsigned long long>(st.published), static_cast<unsigned long long>(st.dropped),
              static_cast<unsigned long long>(st.loan_failed), static_cast<unsigned long long>(st.too_large));
  if (st.published == 0) status = 1;
  sink->reset();  // stops the publisher helper before RouDi goes
  return status;
}
