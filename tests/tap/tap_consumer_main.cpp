// Test helper process: subscribes to a tap service and reports what it gets on stdout, one line per sample:
//   fused <fused_id> <colour crc32c> <range crc32c>
// With --raw 1 it subscribes to the raw-frame service instead:   raw <stream id> <frame id> <crc32c>
// With --mempool N it instead prints RouDi's mempool usage N times (iceoryx introspection, about once a second):
//   mempool <segment> <chunk size> <used chunks> <chunks>   ... then "end" after each snapshot.
// Gives up after --timeout S seconds (default 30) without the samples it wants, so a test never hangs on it.
// With --hold N it keeps the first N samples (never releases them), prints "holding N" and sleeps until killed.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/roudi/introspection_types.hpp"
#include "iceoryx_posh/runtime/posh_runtime.hpp"
#include "record/crc32c.hpp"
#include "tap/roudi.hpp"
#include "tap/tap_subscriber.hpp"

namespace {

int print_mempools(int snapshots, int timeout_s) {
  using namespace iox::roudi;
  if (!rangesift::tap::roudi_present()) return 1;
  const std::string name = "tap-consumer-mempool-" + std::to_string(::getpid());
  iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
  iox::popo::Subscriber<MemPoolIntrospectionInfoContainer> sub(IntrospectionMempoolService);
  std::printf("subscribed\n");
  const rangesift::Nanos give_up = rangesift::monotonic_ns() + static_cast<rangesift::Nanos>(timeout_s) * 1'000'000'000;
  int got = 0;
  while (got < snapshots && rangesift::monotonic_ns() < give_up) {
    sub.take().and_then([&](auto& sample) {
      for (const auto& seg : *sample) {
        for (const auto& mp : seg.m_mempoolInfo) {
          std::printf("mempool %u %u %u %u\n", static_cast<unsigned>(seg.m_id), mp.m_chunkSize, mp.m_usedChunks,
                      mp.m_numChunks);
        }
      }
      std::printf("end\n");
      ++got;
    });
    usleep(20'000);
  }
  return got < snapshots ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rangesift;
  std::string instance = "tap-test";
  int hold = 0;
  int count = 1000000;
  int timeout_s = 30;
  int mempool = 0;
  bool raw = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--instance")) instance = argv[i + 1];
    if (!std::strcmp(argv[i], "--hold")) hold = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--count")) count = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--timeout")) timeout_s = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--mempool")) mempool = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--raw")) raw = std::atoi(argv[i + 1]) != 0;
  }
  setvbuf(stdout, nullptr, _IOLBF, 0);
  if (mempool > 0) return print_mempools(mempool, timeout_s);
  tap::SubscribeOptions o;
  o.instance = instance;
  o.queue_depth = 2;
  o.kinds = {raw ? tap::WireKind::raw : tap::WireKind::fused};
  auto sub = tap::TapSubscriber::create(o);
  if (!sub) {
    std::fprintf(stderr, "tap_consumer: %s\n", sub.error().message().c_str());
    return 1;
  }
  std::printf("subscribed\n");
  std::vector<tap::Sample> held;
  int got = 0;
  const Nanos give_up = monotonic_ns() + static_cast<Nanos>(timeout_s) * 1'000'000'000;
  while (got < count && monotonic_ns() < give_up) {
    (*sub)->wait(200'000'000);
    while (raw && got < count) {
      auto s = (*sub)->take(tap::WireKind::raw);
      if (!s) break;
      auto f = tap::decode_raw(s->bytes());
      if (!f) {
        std::printf("bad %s\n", f.error().message().c_str());
        continue;
      }
      std::printf("raw %u %llu %08x\n", static_cast<unsigned>(f->wire->stream_id),
                  static_cast<unsigned long long>(f->image.meta.frame_id), record::crc32c(f->image.pixels));
      ++got;
    }
    while (auto s = (*sub)->take(tap::WireKind::fused)) {
      auto f = tap::decode_fused(s->bytes());
      if (!f) {
        std::printf("bad %s\n", f.error().message().c_str());
        continue;
      }
      std::printf("fused %llu %08x %08x\n", static_cast<unsigned long long>(f->wire->fused_id),
                  record::crc32c(f->colour.pixels), record::crc32c(f->range.pixels));
      ++got;
      if (static_cast<int>(held.size()) < hold) {
        held.push_back(std::move(*s));
        if (static_cast<int>(held.size()) == hold) {
          std::printf("holding %d\n", hold);
          for (;;) pause();
        }
      }
    }
  }
  if (got < count) std::printf("timeout\n");
  return got < count ? 1 : 0;
}
