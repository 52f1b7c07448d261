// Taps with a real RouDi: attach when RouDi appears, survive RouDi's death, re-attach when it is restarted
// (a new publisher helper process; iceoryx 2.0 registers a process once), survive a consumer SIGKILLed while
// holding samples, deliver the frames intact. Each test runs in its own process.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "record/crc32c.hpp"
#include "roudi_fixture.hpp"
#include "tap/iceoryx_tap.hpp"

namespace rangesift::tap {
namespace {

using namespace testing;

constexpr int kW = 32, kH = 24;
constexpr const char* kConsumer = TAP_CONSUMER_PATH;

TapOptions test_options() {
  TapOptions o;
  o.instance = "tap-test";
  o.roudi_config = kTestRoudiConfig;
  o.max_fused_image_bytes = kW * kH * 5;
  o.retry_ns = 100'000'000;
  return o;
}

// A producer thread feeding on_fused like the fuse stage would, counting calls and the slowest call.
struct Feeder {
  explicit Feeder(TapSink& s) : sink(s), pool("tap-test", 16, kW * kH * 3) {
    thread = std::thread([this] { run(); });
  }
  ~Feeder() {
    stop = true;
    thread.join();
  }
  void run() {
    std::uint64_t id = 0;
    while (!stop) {
      auto c = PooledBuffer::acquire(pool);
      auto r = PooledBuffer::acquire(pool);
      if (c && r) {
        fill(*c, PixelFormat::bgr8, 3, id);
        fill(*r, PixelFormat::range_u16, 2, id);
        const Nanos t0 = monotonic_ns();
        sink.on_fused(id, *c, *r);
        const Nanos dt = monotonic_ns() - t0;
        if (dt > slowest.load()) slowest = dt;
        ++id;
        calls = id;
      }
      c.reset();
      r.reset();
      sleep_until_ns(monotonic_ns() + 5'000'000);
    }
  }
  static void fill(PooledBuffer& b, PixelFormat f, int bpp, std::uint64_t id) {
    auto& m = b.meta();
    m.format = f;
    m.width = kW;
    m.height = kH;
    m.stride = kW * bpp;
    m.frame_id = id;
    m.t_capture_ns = monotonic_ns();
    auto d = b.data();
    for (std::size_t i = 0; i < static_cast<std::size_t>(kW * kH * bpp); ++i) {
      d[i] = static_cast<std::byte>((i + id * 3 + static_cast<std::size_t>(bpp)) & 0xff);
    }
  }
  TapSink& sink;
  FramePool pool;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> calls{0};
  std::atomic<Nanos> slowest{0};
  std::thread thread;
};

void skip_if_roudi_running() {
  if (roudi_present()) GTEST_SKIP() << "a RouDi is already running on this host; these tests start their own";
}

// Tests that begin with RouDi up: a RouDi of their own and a sink attached to it (destroyed before RouDi).
class TapWithRoudi : public ::testing::Test {
 protected:
  void SetUp() override {
    skip_if_roudi_running();
    if (IsSkipped()) return;
    roudi_ = start_roudi();
    auto sink = IceoryxTapSink::create(test_options());
    ASSERT_TRUE(sink) << sink.error().message();
    sink_ = std::move(*sink);
    ASSERT_TRUE(eventually([&] { return sink_->attached(); })) << "did not attach to RouDi";
  }

  Child roudi_;
  std::unique_ptr<IceoryxTapSink> sink_;
};

TEST(Tap, PoolCheckRefusesSamplesLargerThanEveryMempool) {
  auto o = test_options();
  o.max_fused_image_bytes = 1'000'000;  // > 64 KiB, the largest test pool
  auto sink = IceoryxTapSink::create(o);
  ASSERT_FALSE(sink);
  EXPECT_NE(sink.error().what().find("roudi_test.toml"), std::string::npos) << sink.error().what();
  EXPECT_NE(sink.error().what().find("largest mempool"), std::string::npos);
  o.roudi_config = "/nonexistent/roudi.toml";
  EXPECT_FALSE(IceoryxTapSink::create(o));
}

TEST(Tap, StartsWithoutRoudiAndAttachesWhenItStarts) {
  skip_if_roudi_running();
  if (::testing::Test::IsSkipped()) return;
  auto sink = IceoryxTapSink::create(test_options());
  ASSERT_TRUE(sink) << sink.error().message();
  Feeder feeder(**sink);
  sleep_until_ns(monotonic_ns() + 500'000'000);
  EXPECT_FALSE((*sink)->attached());
  const auto before = feeder.calls.load();
  EXPECT_GT(before, 20u) << "the producer was held up while RouDi was absent";
  auto roudi = start_roudi();
  ASSERT_TRUE(roudi_present());
  ASSERT_TRUE(eventually([&] { return (*sink)->attached(); })) << "did not attach after RouDi started";
  Child consumer({kConsumer, "--instance", "tap-test", "--count", "3", "--timeout", "20"}, true);
  EXPECT_EQ(consumer.line(), "subscribed");
  const auto l = consumer.line_starting("fused");
  ASSERT_FALSE(l.empty()) << "no sample reached the consumer";
  EXPECT_GT(feeder.calls.load(), before);
  EXPECT_LT(feeder.slowest.load(), 50'000'000) << "on_fused blocked";
}

TEST_F(TapWithRoudi, SamplesArriveIntact) {
  Child consumer({kConsumer, "--instance", "tap-test", "--count", "5", "--timeout", "20"}, true);
  ASSERT_EQ(consumer.line(), "subscribed");
  Feeder feeder(*sink_);
  for (int i = 0; i < 5; ++i) {
    const auto l = consumer.line_starting("fused");
    ASSERT_FALSE(l.empty());
    unsigned long long id = 0;
    unsigned c = 0, r = 0;
    ASSERT_EQ(std::sscanf(l.c_str(), "fused %llu %x %x", &id, &c, &r), 3) << l;
    // Rebuild what the feeder wrote for this id and compare checksums.
    FramePool pool("ref", 2, kW * kH * 3);
    auto cb = PooledBuffer::acquire(pool);
    auto rb = PooledBuffer::acquire(pool);
    Feeder::fill(*cb, PixelFormat::bgr8, 3, id);
    Feeder::fill(*rb, PixelFormat::range_u16, 2, id);
    EXPECT_EQ(c, record::crc32c(cb->data().first(kW * kH * 3))) << l;
    EXPECT_EQ(r, record::crc32c(rb->data().first(kW * kH * 2))) << l;
  }
}

// Raw frames go the way of the fused pairs: on_raw() only keeps a reference to the pooled frame, the sink's thread
// copies it; the frames arrive intact (stream id, frame id, pixels) and every buffer goes back to the pool.
TEST_F(TapWithRoudi, RawFramesAreHandedOffIntactAndTheirBuffersReturn) {
  Child consumer({kConsumer, "--instance", "tap-test", "--raw", "1", "--count", "6", "--timeout", "20"}, true);
  ASSERT_EQ(consumer.line(), "subscribed");
  FramePool pool("raw-test", 8, kW * kH * 3);
  std::vector<std::string> lines;  // the reader's until it is joined
  std::atomic<int> got{0};
  std::uint64_t id = 0;
  const Nanos give_up = monotonic_ns() + 20'000'000'000;
  std::thread reader([&] {
    for (int i = 0; i < 6; ++i) {
      auto l = consumer.line_starting("raw");
      if (l.empty()) return;
      lines.push_back(l);
      ++got;
    }
  });
  // Like a capture thread: a frame per 5 ms, handed over and released at once (the tap holds its own reference).
  while (got.load() < 6 && monotonic_ns() < give_up) {
    auto f = PooledBuffer::acquire(pool);
    if (!f) {
      ADD_FAILURE() << "pool exhausted: the raw tap holds its buffers";
      break;
    }
    Feeder::fill(*f, PixelFormat::bgr8, 3, id++);
    sink_->on_raw(1, *f);
    f.reset();
    sleep_until_ns(monotonic_ns() + 5'000'000);
  }
  reader.join();
  ASSERT_EQ(lines.size(), 6u);
  for (const auto& l : lines) {
    unsigned stream = 0, crc = 0;
    unsigned long long frame = 0;
    ASSERT_EQ(std::sscanf(l.c_str(), "raw %u %llu %x", &stream, &frame, &crc), 3) << l;
    EXPECT_EQ(stream, 1u) << l;
    FramePool ref("ref", 1, kW * kH * 3);
    auto b = PooledBuffer::acquire(ref);
    Feeder::fill(*b, PixelFormat::bgr8, 3, frame);
    EXPECT_EQ(crc, record::crc32c(b->data().first(kW * kH * 3))) << l;
  }
  EXPECT_TRUE(eventually([&] { return pool.available() == pool.capacity(); }))
      << pool.available() << " of " << pool.capacity() << " buffers back in the pool";
}

// A stopping pipeline frees its camera pools: release_buffers() must give back every frame the sink still holds
// (pending or being copied) before it returns, so no buffer outlives its pool. Each round hands over a frame and
// frees the pool right after.
TEST_F(TapWithRoudi, ReleaseBuffersGivesEveryHeldFrameBackBeforeItsPoolGoes) {
  Child consumer({kConsumer, "--instance", "tap-test", "--raw", "1", "--count", "1000000", "--timeout", "20"}, true);
  ASSERT_EQ(consumer.line(), "subscribed");
  {
    // Frames until the first one reaches the consumer: from then on the sink copies raw frames.
    FramePool warm("release-warm", 4, kW * kH * 3);
    std::atomic<bool> seen{false};
    std::thread feeder([&] {
      for (std::uint64_t id = 0; !seen.load(); ++id) {
        if (auto f = PooledBuffer::acquire(warm)) {
          Feeder::fill(*f, PixelFormat::bgr8, 3, id);
          sink_->on_raw(0, *f);
        }
        sleep_until_ns(monotonic_ns() + 5'000'000);
      }
    });
    const bool got = !consumer.line_starting("raw").empty();
    seen = true;
    feeder.join();
    sink_->release_buffers();
    ASSERT_TRUE(got) << "no raw frame reached the consumer";
  }
  for (int round = 0; round < 200; ++round) {
    FramePool pool("release-test", 2, kW * kH * 3);
    auto f = PooledBuffer::acquire(pool);
    ASSERT_TRUE(f);
    Feeder::fill(*f, PixelFormat::bgr8, 3, static_cast<std::uint64_t>(round));
    sink_->on_raw(0, *f);
    f.reset();
    sink_->release_buffers();
    ASSERT_EQ(pool.available(), pool.capacity()) << "round " << round << ": the sink still holds a frame";
  }
}

TEST_F(TapWithRoudi, ConsumerKilledWhileHoldingSamplesDoesNotDisturbThePublisher) {
  Feeder feeder(*sink_);
  Child consumer({kConsumer, "--instance", "tap-test", "--hold", "2"}, true);
  ASSERT_EQ(consumer.line_starting("holding"), "holding 2");
  // 2 held + 2 queued = the whole 4-chunk pool: loans now fail, the producer does not notice.
  ASSERT_TRUE(eventually([&] { return sink_->stats().loan_failed > 5; })) << "pool never ran dry";
  const auto calls_before = feeder.calls.load();
  consumer.kill_now(SIGKILL);
  // RouDi notices the dead process (keep-alive timeout) and returns its chunks: only then can a new consumer get
  // samples from the 4-chunk pool (nothing is published while nobody subscribes, so that is the check).
  const auto published = sink_->stats().published;
  Child again({kConsumer, "--instance", "tap-test", "--count", "3", "--timeout", "25"}, true);
  ASSERT_EQ(again.line(), "subscribed");
  EXPECT_FALSE(again.line_starting("fused").empty())
      << "the pool did not return to its baseline after the consumer died";
  // The first sample the new consumer sees may be one queued before the kill: wait for a fresh publication.
  EXPECT_TRUE(eventually([&] { return sink_->stats().published > published; }))
      << "published stays at " << published << " after the consumer died";
  EXPECT_GT(feeder.calls.load(), calls_before);
  EXPECT_LT(feeder.slowest.load(), 50'000'000);
}

TEST_F(TapWithRoudi, RoudiKilledMidRunLeavesTheProducerRunning) {
  Feeder feeder(*sink_);
  sleep_until_ns(monotonic_ns() + 200'000'000);
  roudi_.kill_now(SIGKILL);
  ASSERT_TRUE(eventually([&] { return !sink_->attached(); })) << "did not notice RouDi's death";
  const auto calls = feeder.calls.load();
  sleep_until_ns(monotonic_ns() + 500'000'000);
  EXPECT_GT(feeder.calls.load(), calls + 20);
  EXPECT_LT(feeder.slowest.load(), 50'000'000);
}

TEST_F(TapWithRoudi, RoudiRestartedTapsReattachWithoutRestartingTheProducer) {
  const int first_helper = sink_->helper_pid();
  EXPECT_GT(first_helper, 0);
  Feeder feeder(*sink_);
  {
    Child consumer({kConsumer, "--instance", "tap-test", "--count", "2", "--timeout", "20"}, true);
    ASSERT_FALSE(consumer.line_starting("fused").empty()) << "no sample before the restart";
  }
  roudi_.kill_now(SIGKILL);
  ASSERT_TRUE(eventually([&] { return !sink_->attached(); })) << "did not notice RouDi's death";
  const auto calls = feeder.calls.load();
  sleep_until_ns(monotonic_ns() + 300'000'000);
  EXPECT_GT(feeder.calls.load(), calls + 10) << "the producer stalled while RouDi was gone";
  roudi_ = start_roudi();
  ASSERT_TRUE(roudi_present());
  ASSERT_TRUE(eventually([&] { return sink_->attached(); }, 20'000'000'000)) << "did not re-attach";
  EXPECT_NE(sink_->helper_pid(), first_helper);
  EXPECT_EQ(sink_->stats().helper_starts, 2u);
  Child consumer({kConsumer, "--instance", "tap-test", "--count", "2", "--timeout", "20"}, true);
  EXPECT_EQ(consumer.line(), "subscribed");
  EXPECT_FALSE(consumer.line_starting("fused").empty()) << "no sample after the restart";
  EXPECT_LT(feeder.slowest.load(), 50'000'000) << "on_fused blocked";
}

// A graceful RouDi stop SIGTERMs every registered process: that is the publisher helper, not this process
// (is_roudi_process() still routes a stray one to on_roudi_shutdown()); the helper leaves and RouDi exits.
TapSink* g_sink = nullptr;  // for the signal handler only
std::atomic<int> g_foreign_sigterm{0};
void on_sigterm(int, siginfo_t* info, void*) {
  if (g_sink != nullptr && is_roudi_process(info->si_pid)) {
    g_sink->on_roudi_shutdown();
  } else {
    g_foreign_sigterm.fetch_add(1);
  }
}

TEST_F(TapWithRoudi, GracefulRoudiStopDoesNotKillThePublisher) {
  g_sink = sink_.get();
  struct sigaction sa {};
  sa.sa_sigaction = on_sigterm;
  sa.sa_flags = SA_SIGINFO;
  struct sigaction old {};
  sigaction(SIGTERM, &sa, &old);
  Feeder feeder(*sink_);
  EXPECT_FALSE(is_roudi_process(::getpid()));
  EXPECT_TRUE(is_roudi_process(roudi_.pid()));
  ::kill(roudi_.pid(), SIGTERM);
  // RouDi waits for registered processes up to its kill delay (45 s) before SIGKILL: leaving makes it exit now.
  int status = 0;
  const bool exited =
      eventually([&] { return waitpid(roudi_.pid(), &status, WNOHANG) == roudi_.pid(); }, 20'000'000'000);
  EXPECT_TRUE(exited) << "RouDi did not finish its shutdown";
  EXPECT_FALSE(sink_->attached());
  EXPECT_EQ(g_foreign_sigterm.load(), 0);
  const auto calls = feeder.calls.load();
  sleep_until_ns(monotonic_ns() + 300'000'000);
  EXPECT_GT(feeder.calls.load(), calls);
  sigaction(SIGTERM, &old, nullptr);
  g_sink = nullptr;
}

}  // namespace
}  // namespace rangesift::tap
