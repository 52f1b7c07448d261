// Start/stop loops of the whole demo pipeline in-process (every stage thread, the rings, the pools, the synthetic
// cameras), for ThreadSanitizer (label "concurrency", the tsan phase of tests/run-all.sh): each loop creates the
// pipeline, starts it, reads its status from this thread the way the status server does, applies new runtime
// parameters the way SIGHUP does, and stops it. Every other loop stops it at once, while its threads are still
// starting. The colour camera runs at 176x144 so that a loop takes little time under TSan.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/tap.hpp"
#include "net/protocol.hpp"

namespace rangesift::daemon {
namespace {

class ResultCounter : public Tap {
 public:
  void on_result(const net::ResultDatagram& /*result*/) noexcept override {
    results_.fetch_add(1, std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t results() const noexcept { return results_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> results_{0};
};

TEST(DaemonStartStop, DemoPipelineStartsRunsAndStopsRepeatedly) {
  auto cfg = config::load_file(RANGESIFT_DEMO_CONFIG_PATH, nullptr);
  ASSERT_TRUE(cfg) << cfg.error().message();
  cfg->daemon.status_socket.clear();
  for (auto& c : cfg->cameras) {
    c.settings.width = 176;
    c.settings.height = 144;
  }
  const char* env = std::getenv("RANGESIFT_START_STOP_LOOPS");
  const int loops = env != nullptr && *env != '\0' ? std::atoi(env) : 6;
  for (int i = 0; i < loops; ++i) {
    SCOPED_TRACE("loop " + std::to_string(i));
    cfg->output.port = static_cast<std::uint16_t>(20000 + (::getpid() * 7 + i) % 20000);
    ResultCounter counter;
    auto p = Pipeline::create(*cfg, &counter);
    ASSERT_TRUE(p) << p.error().message();
    ASSERT_TRUE((*p)->start());
    if (i % 2 == 1) {
      (*p)->stop();  // while the threads are still starting
      continue;
    }
    const Nanos end = monotonic_ns() + 60'000'000'000;
    std::uint64_t reads = 0;
    while ((!(*p)->all_running() || counter.results() == 0) && monotonic_ns() < end) {
      reads += (*p)->stages().size() + (*p)->totals().results;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_TRUE((*p)->all_running()) << "not running: " << (*p)->not_running();
    EXPECT_GT(counter.results(), 0u) << "no result reached the broadcast stage";
    auto params = (*p)->params();
    params.cutoff = 90 + i;
    params.min_votes = 2 + i % 3;
    EXPECT_TRUE((*p)->apply(params));
    const Nanos until = monotonic_ns() + 200'000'000;
    while (monotonic_ns() < until) {
      reads += (*p)->stages().size() + (*p)->totals().results;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_EQ((*p)->params(), params);
    EXPECT_GT(reads, 0u);
    (*p)->stop();
    (*p)->stop();  // idempotent
  }
}

}  // namespace
}  // namespace rangesift::daemon
