// Hot-path allocation check: a counting global operator new (this test binary only) tallies heap allocations per
// pipeline thread while the demo pipeline runs in-process, after a warm-up. The stages whose per-frame path the
// daemon owns (capture, fusion, broadcast), search and segmentation + rescale must not allocate at all (a thread
// that never allocated does not appear in the report); SIFT is reported per frame. For the segment thread malloc,
// calloc, realloc and posix_memalign are counted too (OpenCV allocates its buffers with them, not operator new);
// a second run turns rescaling on so that grey conversion and area shrinking are on its path.
#include <gtest/gtest.h>
#include <pthread.h>

#include <array>
#include <atomic>
#include <cerrno>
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
  std::atomic<std::uint64_t> count{0};    // operator new
  std::atomic<std::uint64_t> mallocs{0};  // malloc family called directly (OpenCV's fastMalloc, C code)
  char name[16]{};
};
std::array<ThreadSlot, 64> g_slots;
std::atomic<int> g_next_slot{0};
std::atomic<bool> g_counting{false};
thread_local int t_slot = -1;

ThreadSlot* my_slot() noexcept {
  if (t_slot < 0) {
    t_slot = g_next_slot.fetch_add(1);
    if (t_slot >= static_cast<int>(g_slots.size())) t_slot = static_cast<int>(g_slots.size()) - 1;
    pthread_getname_np(pthread_self(), g_slots[static_cast<std::size_t>(t_slot)].name, 16);  // prctl: no malloc
  }
  return &g_slots[static_cast<std::size_t>(t_slot)];
}

void count_one() noexcept {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  my_slot()->count.fetch_add(1, std::memory_order_relaxed);
}

void count_malloc() noexcept {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  my_slot()->mallocs.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

// The malloc family forwards to glibc's implementation (operator new below uses it directly, so the two counts do
// not overlap).
extern "C" void* __libc_malloc(std::size_t);                 // NOLINT
extern "C" void* __libc_calloc(std::size_t, std::size_t);    // NOLINT
extern "C" void* __libc_realloc(void*, std::size_t);         // NOLINT
extern "C" void* __libc_memalign(std::size_t, std::size_t);  // NOLINT
extern "C" void __libc_free(void*);                          // NOLINT
extern "C" void* malloc(std::size_t n) noexcept {
  count_malloc();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) noexcept {
  count_malloc();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) noexcept {
  count_malloc();
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** p, std::size_t align, std::size_t n) noexcept {
  count_malloc();
  *p = __libc_memalign(align, n);
  return *p != nullptr ? 0 : ENOMEM;
}

void* operator new(std::size_t n) {
  count_one();
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  count_one();
  if (void* p =
          __libc_memalign(static_cast<std::size_t>(a), (n + static_cast<std::size_t>(a) - 1) /
                                                           static_cast<std::size_t>(a) * static_cast<std::size_t>(a))) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

// Runs the demo pipeline with `cfg`, counts after a warm-up, and checks the threads whose names `must_be_zero`
// accepts (operator new), and the segment thread for the malloc family too.
template <class Pred>
void run_and_check(rangesift::config::Config cfg, Pred must_be_zero) {
  cfg.daemon.status_socket.clear();
  cfg.output.port = 20000 + (::getpid() + g_next_slot.load()) % 20000;
  const int first_slot = g_next_slot.load();  // slots of this run's threads start here (new threads, new slots)
  auto p = rangesift::daemon::Pipeline::create(cfg);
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
  for (int i = first_slot; i < std::min<int>(g_next_slot.load(), static_cast<int>(g_slots.size())); ++i) {
    const auto& s = g_slots[static_cast<std::size_t>(i)];
    const std::string name(s.name);
    const auto n = s.count.load();
    const auto m = s.mallocs.load();
    std::printf(
        "[ alloc ] thread %-10s %6llu new + %6llu malloc over %llu colour frames / %llu results (%.2f per frame)\n",
        name.c_str(), static_cast<unsigned long long>(n), static_cast<unsigned long long>(m),
        static_cast<unsigned long long>(frames), static_cast<unsigned long long>(results),
        frames ? static_cast<double>(n + m) / static_cast<double>(frames) : 0.0);
    if (must_be_zero(name)) {
      EXPECT_EQ(n, 0u) << "thread " << name << " allocated (operator new) on the frame path";
    }
    if (name == "segment") {
      EXPECT_EQ(m, 0u) << "the segment thread allocated (malloc family) on the frame path";
    }
  }
}

rangesift::config::Config demo_config() {
  auto cfg = rangesift::config::load_file(RANGESIFT_DEMO_CONFIG_PATH, nullptr);
  EXPECT_TRUE(cfg) << cfg.error().message();
  return cfg ? *cfg : rangesift::config::Config{};
}

TEST(HotPath, NoAllocationsPerFrameAfterWarmUp) {
  run_and_check(demo_config(), [](const std::string& name) {
    return name.starts_with("cap-") || name == "fusion" || name == "search" || name == "broadcast" || name == "segment";
  });
}

// The product default: segments rescaled (grey conversion + area shrink) before SIFT. Only the segment thread is
// checked here: rescaled segments change the SIFT/search workload, which has its own warm-up.
TEST(HotPath, SegmentStageWithRescaleAllocatesNothing) {
  auto cfg = demo_config();
  cfg.rescale.enabled = true;
  run_and_check(cfg, [](const std::string& name) { return name == "segment"; });
}
