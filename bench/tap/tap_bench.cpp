// bench_tap: what a tap costs the pipeline, and the iceoryx hop latency, at 320x240 and 1296x964, 50 fps.
//   per-frame cost on the calling (fusion) thread of TapSink::on_fused_copy: loan + copy + publish,
//     without a consumer and with one consumer attached, against a plain memcpy of the same bytes (reference);
//   hop latency: publish -> a consumer process has the sample (CLOCK_MONOTONIC of one host), p50/p99/max.
// Needs RouDi: uses a running one, else starts iox-roudi with config/roudi.toml (killed at the end).
//   bench_tap [--smoke]        (--smoke: a few frames, checks that it runs)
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
#include "tap/iceoryx_tap.hpp"
#include "tap/tap_subscriber.hpp"

extern char** environ;
using namespace rangesift;

namespace {

pid_t spawn(std::vector<std::string> argv, int* out_fd) {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  int fds[2] = {-1, -1};
  if (out_fd != nullptr && pipe(fds) == 0) {
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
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

Percentiles pct(std::vector<Nanos> v) {
  return v.empty() ? Percentiles{} : percentiles(v.data(), static_cast<std::uint32_t>(v.size()));
}

// Consumer mode: takes `count` fused samples and prints hop latency percentiles.
int consume(const std::string& instance, int count) {
  tap::SubscribeOptions o;
  o.instance = instance;
  o.runtime_name = "bench-tap-consumer-" + std::to_string(getpid());
  auto sub = tap::TapSubscriber::create(o);
  if (!sub) return 1;
  std::vector<Nanos> hops;
  const Nanos give_up = monotonic_ns() + 60'000'000'000;
  std::printf("ready\n");
  std::fflush(stdout);
  while (static_cast<int>(hops.size()) < count && monotonic_ns() < give_up) {
    (*sub)->wait(50'000'000);
    while (auto s = (*sub)->take(tap::WireKind::fused)) {
      const Nanos now = monotonic_ns();
      auto f = tap::decode_fused(s->bytes());
      if (f) hops.push_back(now - f->wire->header.t_publish_ns);
    }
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

}  // namespace

int main(int argc, char** argv) {
  const bool smoke = argc > 1 && std::strcmp(argv[1], "--smoke") == 0;
  if (argc > 3 && std::strcmp(argv[1], "--consume") == 0) return consume(argv[2], std::atoi(argv[3]));

  pid_t roudi = -1;
  if (!tap::roudi_present()) {
    unlink("/tmp/roudi");
    roudi = spawn({"/usr/bin/iox-roudi", "-c", RANGESIFT_SOURCE_DIR "/config/roudi.toml", "-l", "error"}, nullptr);
    for (int i = 0; i < 100 && !tap::roudi_present(); ++i) usleep(50'000);
    if (!tap::roudi_present()) {
      std::printf("bench_tap: iox-roudi did not start: nothing measured\n");
      return smoke ? 0 : 1;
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
  for (int i = 0; i < 200 && !(*sink)->attached(); ++i) usleep(20'000);
  const int frames = smoke ? 10 : 250;  // 5 s at 50 fps per phase
  std::printf("bench_tap: %d frames per phase at 50 fps%s\n", frames, smoke ? " (smoke)" : "");
  std::printf("%-10s %-22s %10s %10s %10s\n", "size", "per-frame cost on caller", "p50 us", "p99 us", "max us");
  int status = 0;
  for (const Case c : {Case{320, 240}, Case{1296, 964}}) {
    std::vector<std::byte> colour(static_cast<std::size_t>(c.w) * c.h * 3),
        range(static_cast<std::size_t>(c.w) * c.h * 2);
    std::vector<std::byte> sink_copy(colour.size() + range.size());
    for (std::size_t i = 0; i < colour.size(); ++i) colour[i] = static_cast<std::byte>(i * 7);
    FrameMeta cm, rm;
    cm.format = PixelFormat::bgr8;
    cm.width = rm.width = c.w;
    cm.height = rm.height = c.h;
    cm.stride = c.w * 3;
    rm.format = PixelFormat::range_u16;
    rm.stride = c.w * 2;
    auto phase = [&](const char* what, bool publish) {
      std::vector<Nanos> cost;
      Nanos next = monotonic_ns();
      for (int i = 0; i < frames; ++i) {
        sleep_until_ns(next);
        next += 20'000'000;
        cm.frame_id = rm.frame_id = static_cast<std::uint64_t>(i);
        const Nanos t0 = monotonic_ns();
        if (publish) {
          (*sink)->on_fused_copy(cm.frame_id, cm, colour, rm, range);
        } else {
          std::memcpy(sink_copy.data(), colour.data(), colour.size());
          std::memcpy(sink_copy.data() + colour.size(), range.data(), range.size());
        }
        cost.push_back(monotonic_ns() - t0);
      }
      const auto p = pct(cost);
      std::printf("%4dx%-5d %-22s %10.1f %10.1f %10.1f\n", c.w, c.h, what, ns_to_us(p.p50), ns_to_us(p.p99),
                  ns_to_us(p.max));
      return p;
    };
    const auto ref = phase("memcpy (reference)", false);
    const auto alone = phase("tap, no consumer", true);
    int fd = -1;
    const pid_t consumer = spawn({"/proc/self/exe", "--consume", instance, std::to_string(frames - 5)}, &fd);
    FILE* out = fdopen(fd, "r");
    char line[256] = {};
    if (out == nullptr || std::fgets(line, sizeof line, out) == nullptr) {
      std::printf("bench_tap: consumer did not start\n");
      status = 1;
      break;
    }
    usleep(300'000);  // subscription reaches the publisher
    const auto with = phase("tap, 1 consumer", true);
    long long p50 = 0, p99 = 0, mx = 0;
    std::size_t n = 0;
    if (std::fgets(line, sizeof line, out) != nullptr &&
        std::sscanf(line, "hop %lld %lld %lld %zu", &p50, &p99, &mx, &n) == 4) {
      std::printf("%4dx%-5d %-22s %10.1f %10.1f %10.1f   (%zu samples)\n", c.w, c.h, "iceoryx hop latency",
                  static_cast<double>(p50) / 1e3, static_cast<double>(p99) / 1e3, static_cast<double>(mx) / 1e3, n);
    } else {
      std::printf("bench_tap: no hop latency from the consumer\n");
      status = smoke ? status : 1;
    }
    std::printf("%4dx%-5d ratio tap/memcpy p50: %.2f (no consumer), %.2f (1 consumer)\n", c.w, c.h,
                static_cast<double>(alone.p50) / std::max<Nanos>(1, ref.p50),
                static_cast<double>(with.p50) / std::max<Nanos>(1, ref.p50));
    std::fclose(out);
    kill(consumer, SIGKILL);
    waitpid(consumer, nullptr, 0);
  }
  const auto st = (*sink)->stats();
  std::printf("published %llu, loan failures %llu, too large %llu\n", static_cast<unsigned long long>(st.published),
              static_cast<unsigned long long>(st.loan_failed), static_cast<unsigned long long>(st.too_large));
  sink->reset();
  if (roudi > 0) {
    kill(roudi, SIGKILL);  // SIGKILL: a graceful stop would SIGTERM this process
    waitpid(roudi, nullptr, 0);
  }
  return status;
}
