// Hot-path allocation check: a counting global allocator (tests/support/counting_allocator.hpp, this test binary only)
// tallies heap allocations per pipeline thread while the demo pipeline runs in-process, after a warm-up. No pipeline
// thread may allocate on the frame path: capture, fusion, segmentation + rescale, the SIFT workers (they reserve for
// the largest segment at start-up), search and broadcast (a thread that never allocated does not appear in the
// report). operator new and the malloc family (OpenCV's fastMalloc, Highway's AllocateAligned, C code) are counted
// separately; both must stay at zero. A second run turns rescaling on (grey conversion and area shrinking on the
// segment thread's path, smaller and differently sized segments for SIFT and search).
#include <execinfo.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "daemon/pipeline.hpp"
#include "dds/participant.hpp"
#include "drivers/netns.hpp"  // tests/drivers
#include "support/counting_allocator.hpp"

namespace {

struct ThreadSlot {
  std::atomic<std::uint64_t> count{0};    // operator new
  std::atomic<std::uint64_t> mallocs{0};  // malloc family called directly
  char name[16]{};
  // Call stack of the thread's first counted allocation, so that a failure says where (CI runs are not
  // reproducible at will). Written once, by the thread itself, before `count`/`mallocs` leave 0.
  std::array<void*, 32> first_stack{};
  int first_depth = 0;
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

}  // namespace

thread_local bool t_in_backtrace = false;

void rangesift::testing::on_allocation(AllocKind kind) noexcept {
  if (!g_counting.load(std::memory_order_relaxed) || t_in_backtrace) return;
  ThreadSlot* slot = my_slot();
  if (slot->first_depth == 0 && slot->count.load(std::memory_order_relaxed) == 0 &&
      slot->mallocs.load(std::memory_order_relaxed) == 0) {
    t_in_backtrace = true;  // the unwinder is loaded before counting starts, but stay safe against re-entry
    slot->first_depth = ::backtrace(slot->first_stack.data(), static_cast<int>(slot->first_stack.size()));
    t_in_backtrace = false;
  }
  (kind == AllocKind::new_op ? slot->count : slot->mallocs).fetch_add(1, std::memory_order_relaxed);
}

bool pipeline_thread(const std::string& name) {
  return name.starts_with("cap-") || name.starts_with("sift-") || name == "fusion" || name == "segment" ||
         name == "search" || name == "broadcast";
}

// Runs the demo pipeline with `cfg`, counts after a warm-up, and checks that no pipeline thread allocated.
// `ready` (if set) is waited for before the warm-up starts; `check` (if set) looks at the totals of the counted span.
void run_and_check(rangesift::config::Config cfg,
                   const std::function<bool(rangesift::daemon::Pipeline&)>& ready = nullptr,
                   const std::function<void(const rangesift::daemon::PipelineTotals&,
                                            const rangesift::daemon::PipelineTotals&)>& check = nullptr) {
  cfg.daemon.status_socket.clear();
  cfg.output.port = 20000 + (::getpid() + g_next_slot.load()) % 20000;
  const int first_slot = g_next_slot.load();  // slots of this run's threads start here (new threads, new slots)
  auto p = rangesift::daemon::Pipeline::create(cfg);
  ASSERT_TRUE(p) << p.error().message();
  ASSERT_TRUE((*p)->start());
  if (ready) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!ready(**p) && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(ready(**p)) << "not ready within 20 s";
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));  // warm-up: every buffer grows to its working size
  const auto totals_before = (*p)->totals();
  const auto before = totals_before.results;
  const auto frames_before = (*p)->stages()[0].perf.cycles;
  {
    std::array<void*, 4> warm{};  // loads the unwinder (libgcc_s) now: the first backtrace() allocates
    (void)::backtrace(warm.data(), static_cast<int>(warm.size()));
  }
  g_counting = true;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  g_counting = false;
  const auto totals_after = (*p)->totals();
  const auto results = totals_after.results - before;
  const auto frames = (*p)->stages()[0].perf.cycles - frames_before;
  const auto sift_growths = (*p)->totals().sift_growths;
  (*p)->stop();
  ASSERT_GT(results, 10u) << "the pipeline must have produced results while counting";
  if (check) check(totals_before, totals_after);
  // The start-up reservation covers every demo segment from the first frame on, not only after the warm-up.
  EXPECT_EQ(sift_growths, 0u) << "a SIFT job outgrew the workers' start-up reservation";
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
    if (!pipeline_thread(name)) continue;
    EXPECT_EQ(n, 0u) << "thread " << name << " allocated (operator new) on the frame path";
    EXPECT_EQ(m, 0u) << "thread " << name << " allocated (malloc family) on the frame path";
    if (n + m > 0 && s.first_depth > 0) {  // module(+offset) lines: `addr2line -fCe MODULE OFFSET` names them
      std::printf("[ alloc ] thread %s, first allocation at:\n", name.c_str());
      std::fflush(stdout);
      ::backtrace_symbols_fd(s.first_stack.data(), s.first_depth, STDOUT_FILENO);
    }
  }
}

rangesift::config::Config demo_config() {
  auto cfg = rangesift::config::load_file(RANGESIFT_DEMO_CONFIG_PATH, nullptr);
  EXPECT_TRUE(cfg) << cfg.error().message();
  return cfg ? *cfg : rangesift::config::Config{};
}

// The counter counts (a check that cannot fail is a defect): both kinds, on this thread.
TEST(HotPath, CounterCountsBothKinds) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";

  void* (*volatile do_malloc)(std::size_t) = &std::malloc;  // through a pointer: the call cannot be elided
  (void)my_slot();
  const int slot = t_slot;
  const auto n0 = g_slots[static_cast<std::size_t>(slot)].count.load();
  const auto m0 = g_slots[static_cast<std::size_t>(slot)].mallocs.load();
  g_counting = true;
  void* a = ::operator new(64);
  void* b = do_malloc(64);
  g_counting = false;
  ::operator delete(a);
  std::free(b);
  EXPECT_EQ(g_slots[static_cast<std::size_t>(slot)].count.load() - n0, 1u);
  EXPECT_EQ(g_slots[static_cast<std::size_t>(slot)].mallocs.load() - m0, 1u);
}

TEST(HotPath, NoAllocationsPerFrameAfterWarmUp) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";
  run_and_check(demo_config());
}

// The product default: segments rescaled (grey conversion + area shrink) before SIFT.
TEST(HotPath, NoAllocationsPerFrameWithRescale) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";

  auto cfg = demo_config();
  cfg.rescale.enabled = true;
  run_and_check(cfg);
}

// Segments too small for SIFT (unrescaled boxes of a few range pixels: small or far objects, fragments) are
// skipped without building the Sifter's refusal message, a heap string. A small poster is added to the scene, and
// the segment stage keeps blobs of its size, so such segments occur while counting.
TEST(HotPath, NoAllocationsPerFrameWithSegmentsTooSmallForSift) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";

  auto cfg = demo_config();
  ASSERT_FALSE(cfg.scene.objects.empty());
  auto small = cfg.scene.objects.front();
  small.width_mm = 40;  // ~7 colour pixels wide at 3 m
  small.x = 0;
  small.y = 0.6;
  small.near_mm = 3000;
  small.period_s = 0;
  cfg.scene.objects.push_back(small);
  cfg.segment.min_area_px = 4;
  run_and_check(cfg, nullptr,
                [](const rangesift::daemon::PipelineTotals& a, const rangesift::daemon::PipelineTotals& b) {
                  EXPECT_GT(b.sift_too_small, a.sift_too_small) << "no segment too small for SIFT while counting";
                });
}

// [offload] remote-search with a live searcher (`rangesift worker`, a subprocess in this test's private network
// namespace, lo only): the pipeline threads still allocate nothing per frame while descriptors go out and answers
// come back. The offload thread is reported, not judged: it calls into Cyclone DDS, whose dds_write and dds_take
// allocate inside Cyclone (the serialised sample, the received one).
TEST(HotPath, NoAllocationsPerFrameWithARemoteSearcher) {
  if (!RANGESIFT_COUNTING_ALLOCATOR) GTEST_SKIP() << "sanitizer build: the sanitizer owns the allocator";
  if (!rangesift::dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  auto cfg = demo_config();
  cfg.offload.mode = rangesift::config::OffloadMode::remote_search;
  cfg.dds.domain_id = 41;
  cfg.dds.interfaces = {"lo"};
  std::vector<std::string> env_text{"RANGESIFT__DDS__DOMAIN_ID=41", "RANGESIFT__DDS__INTERFACES=[\"lo\"]",
                                    "RANGESIFT__OFFLOAD__MODE=\"remote-search\""};
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_text{RANGESIFT_CLI_PATH,         "worker",    "--config",
                                     RANGESIFT_DEMO_CONFIG_PATH, "--seconds", "60"};
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t worker = -1;
  ASSERT_EQ(posix_spawn(&worker, argv[0], nullptr, nullptr, argv.data(), envp.data()), 0);
  run_and_check(
      cfg, [](rangesift::daemon::Pipeline& p) { return p.totals().offload.workers == 1; },
      [](const rangesift::daemon::PipelineTotals& a, const rangesift::daemon::PipelineTotals& b) {
        EXPECT_GT(b.offload.results, a.offload.results + 10) << "the searcher answered while counting";
        EXPECT_EQ(b.offload.workers, 1u);
      });
  ::kill(worker, SIGTERM);
  int status = 0;
  ::waitpid(worker, &status, 0);
}
