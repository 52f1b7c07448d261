// Hot-path allocation check: a counting global operator new (this test binary only) tallies heap allocations per
// pipeline thread while the demo pipeline runs in-process, after a warm-up. The stages whose per-frame path the
// daemon owns (capture, fusion, broadcast) and search must not allocate at all (a thread that never allocated
// does not appear in the report); segment and SIFT are reported per frame (OpenCV contours/morphology allocate).
#include <gtest/gtest.h>
#include <pthread.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <thread>

#include "config/config.hpp"
#include "daemon/pipeline.hpp"

namespace {

struct ThreadSlot {
  std::atomic<std::uint64_t> count{0};
  char name[16]{};
};
std::array<ThreadSlot, 64> g_slots;
std::atomic<int> g_next_slot{0};
std::atomic<bool> g_counting{false};
thread_local int t_slot = -1;

void count_one() noexcept {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  if (t_slot < 0) {
    t_slot = g_next_slot.fetch_add(1);
    if (t_slot >= static_cast<int>(g_slots.size())) t_slot = static_cast<int>(g_slots.size()) - 1;
    pthread_getname_np(pthread_self(), g_slots[static_cast<std::size_t>(t_slot)].name, 16);
  }
  g_slots[static_cast<std::size_t>(t_slot)].count.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

void* operator new(std::size_t n) {
  count_one();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  count_one();
  if (void* p = std::aligned_alloc(
          static_cast<std::size_t>(a),
          (n + static_cast<std::size_t>(a) - 1) / static_cast<std::size_t>(a) * static_cast<std::size_t>(a))) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

TEST(HotPath, NoAllocationsPerFrameAfterWarmUp) {
  std::map<std::string, std::string> unused;
  auto cfg = rangesift::config::load_file(RANGESIFT_DEMO_CONFIG_PATH, nullptr);
  ASSERT_TRUE(cfg) << cfg.error().message();
  cfg->daemon.status_socket.clear();
  cfg->output.port = 20000 + ::getpid() % 20000;
  auto p = rangesift::daemon::Pipeline::create(*cfg);
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_TRUE((*p)->start());
  std::this_thread::sleep_for(std::chrono::seconds(3));  // warm-up: every buffer grows to its working size
  const auto before = (*p)->totals().results;
  const auto frames_before = (*p)->stages()[0].perf.cycles;
  g_counting = true;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  g_counting = false;
  const auto results = (*p)->totals().results - before;
  const auto frames = (*p)->stages()[0].perf.cycles - frames_before;
  (*p)->stop();
  ASSERT_GT(results, 10u) << "the pipeline must have produced results while counting";
  for (int i = 0; i < std::min<int>(g_next_slot.load(), static_cast<int>(g_slots.size())); ++i) {
    const auto& s = g_slots[static_cast<std::size_t>(i)];
    const std::string name(s.name);
    const auto n = s.count.load();
    std::printf("[ alloc ] thread %-10s %6llu allocations over %llu colour frames / %llu results (%.2f per frame)\n",
                name.c_str(), static_cast<unsigned long long>(n), static_cast<unsigned long long>(frames),
                static_cast<unsigned long long>(results),
                frames ? static_cast<double>(n) / static_cast<double>(frames) : 0.0);
    if (name.starts_with("cap-") || name == "fusion" || name == "search" || name == "broadcast") {
      EXPECT_EQ(n, 0u) << "thread " << name << " allocated on the frame path";
    }
  }
}
