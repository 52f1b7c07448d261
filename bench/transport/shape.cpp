#include "bench/transport/shape.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <latch>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "base/thread.hpp"
#include "bench/transport/board.hpp"
#include "ipc/spsc_ring.hpp"
#ifdef RANGESIFT_BENCH_REAL_SIFT
#include <opencv2/imgcodecs.hpp>

#include "search/exact_index.hpp"
#include "sift/sifter.hpp"
#endif

namespace rangesift::bench {

inline constexpr int kMaxSteps = 8;

struct ShapeFrame {
  std::uint64_t seq = 0;
  Nanos t_capture_ns = 0;
  Nanos work_ns[kMaxSteps] = {};
  cv::Mat source;  // the camera's frame (shared, read-only)
  cv::Mat colour, grey, segment;
  std::vector<cv::Mat> scales;
  cv::Mat descriptors, distances;
  const cv::Mat* database = nullptr;
  double checksum = 0;  // keeps the optimiser honest
#ifdef RANGESIFT_BENCH_REAL_SIFT
  sift::Features features;
  std::vector<search::Neighbour> neighbours;
#endif
};

namespace {

Nanos pct(std::vector<Nanos> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Shared {
  cv::Mat source;
  cv::Mat database;
};

const Shared& shared_inputs() {
  static const Shared s = [] {
    Shared x;
    x.source.create(964, 1296, CV_8UC3);
    cv::RNG rng(7);
    cv::Mat small(121, 162, CV_8UC3);
    rng.fill(small, cv::RNG::UNIFORM, 0, 256);
    cv::resize(small, x.source, x.source.size(), 0, 0, cv::INTER_CUBIC);  // textured, not noise
    x.database.create(2000, 128, CV_32F);
    rng.fill(x.database, cv::RNG::UNIFORM, 0.f, 1.f);
    return x;
  }();
  return s;
}

void run_steps(const ShapeWorkload& w, ShapeFrame& f, int first, int count) {
  for (int s = first; s < first + count; ++s) {
    const Nanos t0 = monotonic_ns();
    w.steps[static_cast<std::size_t>(s)].run(f);
    f.work_ns[s] = monotonic_ns() - t0;
  }
}

}  // namespace

ShapeWorkload stand_in_workload() {
  ShapeWorkload w;
  w.what =
      "stand-in: capture copy of a 1296x964 BGR frame; segment = grey + crop the central 648x482 box; "
      "sift = one 6-level Gaussian octave + 5 DoG + 3x3 extremum dilation on the segment; search = 256x128 query "
      "vs 2000x128 database by GEMM (float)";
  w.steps.push_back({"capture", [](ShapeFrame& f) { f.source.copyTo(f.colour); }});
  w.steps.push_back({"segment", [](ShapeFrame& f) {
                       cv::cvtColor(f.colour, f.grey, cv::COLOR_BGR2GRAY);
                       f.segment = f.grey(cv::Rect(324, 241, 648, 482));
                     }});
  w.steps.push_back({"sift", [](ShapeFrame& f) {
                       f.scales.resize(6);
                       f.segment.convertTo(f.scales[0], CV_32F, 1.0 / 255);
                       double sigma = 1.6;
                       for (std::size_t i = 1; i < f.scales.size(); ++i) {
                         cv::GaussianBlur(f.scales[i - 1], f.scales[i], cv::Size(), sigma);
                         sigma *= 1.26;
                       }
                       cv::Mat dog, peaks;
                       double acc = 0;
                       for (std::size_t i = 1; i < f.scales.size(); ++i) {
                         cv::subtract(f.scales[i], f.scales[i - 1], dog);
                         cv::dilate(dog, peaks, cv::Mat());
                         acc += peaks.at<float>(10, 10);
                       }
                       f.descriptors = f.scales[2](cv::Rect(0, 0, 128, 256)).clone();
                       f.checksum += acc;
                     }});
  w.steps.push_back({"search", [](ShapeFrame& f) {
                       cv::gemm(f.descriptors, *f.database, 1.0, cv::noArray(), 0.0, f.distances, cv::GEMM_2_T);
                       double mx = 0;
                       cv::minMaxLoc(f.distances, nullptr, &mx);
                       f.checksum += mx;
                     }});
  return w;
}

#ifdef RANGESIFT_BENCH_REAL_SIFT
ShapeWorkload real_sift_workload(const std::string& image_path) {
  // The real stages: our Sifter (single octave, as on a rescaled segment) and the exact scan of the Searcher.
  struct Shared {
    cv::Mat source;
    std::unique_ptr<search::ExactIndex> index;
    std::size_t db_rows = 0;
  };
  auto shared = std::make_shared<Shared>();
  cv::Mat photo = cv::imread(image_path, cv::IMREAD_COLOR);
  if (photo.empty()) throw std::runtime_error("cannot read " + image_path);
  cv::resize(photo, shared->source, cv::Size(1296, 964), 0, 0, cv::INTER_LINEAR);
  {
    sift::Sifter mo;  // database: multi-octave over the whole photograph
    sift::Features f;
    if (auto st = mo.process(shared->source, f); !st) throw std::runtime_error(st.error().message());
    shared->db_rows = f.size();
    shared->index = std::make_unique<search::ExactIndex>(f.descriptors.data(), f.size());
  }
  ShapeWorkload w;
  w.what = "real stages: capture copy of a 1296x964 BGR photograph (" + image_path +
           "); segment = grey + crop the central 648x482 box; sift = rangesift::sift::Sifter single-octave on the "
           "segment; search = search::ExactIndex over " +
           std::to_string(shared->db_rows) + " multi-octave descriptors of the whole photograph";
  w.steps.push_back({"capture", [shared](ShapeFrame& f) { shared->source.copyTo(f.colour); }});
  w.steps.push_back({"segment", [](ShapeFrame& f) {
                       cv::cvtColor(f.colour, f.grey, cv::COLOR_BGR2GRAY);
                       f.segment = f.grey(cv::Rect(324, 241, 648, 482)).clone();
                     }});
  w.steps.push_back({"sift", [](ShapeFrame& f) {
                       thread_local sift::Sifter so([] {
                         sift::SiftOptions o;
                         o.octaves = 1;
                         return o;
                       }());
                       if (auto st = so.process(f.segment, f.features); !st) f.checksum = -1;
                     }});
  w.steps.push_back({"search", [shared](ShapeFrame& f) {
                       f.neighbours.resize(f.features.size());
                       if (!f.features.descriptors.empty()) {
                         shared->index->search(f.features.descriptors.data(), f.features.size(), f.neighbours.data());
                       }
                       f.checksum += static_cast<double>(f.neighbours.size());
                     }});
  return w;
}
#endif

namespace {

// One run of a layout. synchronous: one frame in flight (latency); else slots = stages + 2 (throughput).
struct Measured {
  std::vector<Nanos> e2e, work, overhead;
  std::vector<Nanos> step_work;  // per step, summed over frames
  double seconds = 0;
  Nanos cpu_ns = 0;
};

Measured run_layout(const ShapeWorkload& w, const ShapeLayout& layout, std::uint64_t frames, bool synchronous,
                    const std::vector<int>& cpu_of_stage = {}) {
  const std::vector<int>& groups = layout.groups;
  auto workers_of = [&](int s) {
    return layout.workers.empty() ? 1 : std::max(1, layout.workers[static_cast<std::size_t>(s)]);
  };
  const Shared& in = shared_inputs();
  const int stages = static_cast<int>(groups.size());
  const int slots = synchronous ? 1 : stages + 2;
  std::vector<ShapeFrame> pool(static_cast<std::size_t>(slots));
  for (auto& f : pool) {
    f.source = in.source;
    f.database = &in.database;
  }
  const int steps = static_cast<int>(w.steps.size());
  Measured m;
  m.e2e.reserve(frames);
  m.step_work.assign(static_cast<std::size_t>(steps), 0);
  // rings[0][0]: free slots back to the producer; rings[s][k]: into stage s. Between two stages frame n takes ring
  // n % max(workers either side), so each ring has one producer and one consumer (worker k of a pool takes the frames
  // n = k mod its size, in order; a single-worker stage next to a pool collects them round-robin, in order).
  std::vector<std::vector<std::unique_ptr<ipc::SpscRing<std::uint32_t>>>> rings(static_cast<std::size_t>(stages));
  auto fan = [&](int s) { return s == 0 ? 1 : std::max(workers_of(s - 1), workers_of(s)); };
  for (int s = 0; s < stages; ++s)
    for (int k = 0; k < fan(s); ++k)
      rings[static_cast<std::size_t>(s)].push_back(std::make_unique<ipc::SpscRing<std::uint32_t>>(slots + 1));
  auto ring = [&](int s, std::uint64_t n) -> ipc::SpscRing<std::uint32_t>& {
    return *rings[static_cast<std::size_t>(s)][static_cast<std::size_t>(n % static_cast<std::uint64_t>(fan(s)))];
  };
  std::atomic<Nanos> cpu{0};
  std::mutex finish_mutex;
  auto push = [](ipc::SpscRing<std::uint32_t>& r, std::uint32_t v) {
    while (!r.try_push(v)) std::this_thread::yield();  // never happens: each ring holds every slot
  };
  auto finish = [&](ShapeFrame& f) {
    const Nanos now = monotonic_ns();
    Nanos work = 0;
    for (int s = 0; s < steps; ++s) {
      work += f.work_ns[s];
      m.step_work[static_cast<std::size_t>(s)] += f.work_ns[s];
    }
    m.e2e.push_back(now - f.t_capture_ns);
    m.work.push_back(work);
    m.overhead.push_back(now - f.t_capture_ns - work);
  };
  // Every stage thread first runs its steps once on a private frame (the thread_local Sifter reserves its buffers
  // then), and the clock starts only when all are warm: the loop's thread was warmed by run_shape, so a pipeline
  // must not be charged for first-call allocations the loop no longer pays.
  int threads_total = 0;
  for (int st = 0; st < stages; ++st) threads_total += workers_of(st);
  std::latch warm(stages > 1 ? threads_total + 1 : 1);
  Nanos t0 = monotonic_ns();
  if (stages == 1) {
    const Nanos c0 = thread_cpu_ns();
    for (std::uint64_t i = 0; i < frames; ++i) {
      ShapeFrame& f = pool[0];
      f.seq = i;
      f.t_capture_ns = monotonic_ns();
      run_steps(w, f, 0, steps);
      finish(f);
    }
    cpu = thread_cpu_ns() - c0;
  } else {
    std::vector<std::thread> threads;
    // Free slots first: the producer waits for the warm-up latch before taking one, so only this thread pushes here
    // until the last stage starts handing slots back.
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(slots); ++i) push(*rings[0][0], i);
    for (int s = 0; s < stages; ++s) {
      int first = 0;
      for (int k = 0; k < s; ++k) first += groups[static_cast<std::size_t>(k)];
      const int pool_size = workers_of(s);
      for (int k = 0; k < pool_size; ++k) {
        threads.emplace_back([&, s, first, k, pool_size] {
          if (!cpu_of_stage.empty()) (void)pin_current_thread({cpu_of_stage[static_cast<std::size_t>(s)]});
          ShapeFrame scratch;
          scratch.source = in.source;
          scratch.database = &in.database;
          run_steps(w, scratch, 0, first + groups[static_cast<std::size_t>(s)]);
          warm.arrive_and_wait();
          const Nanos c0 = rusage_cpu_ns(false);
          const bool last = s == stages - 1;
          // Worker k of a pool of P runs frames k, k+P, k+2P, ...
          const std::uint64_t mine =
              frames > static_cast<std::uint64_t>(k)
                  ? (frames - static_cast<std::uint64_t>(k) + static_cast<std::uint64_t>(pool_size) - 1) /
                        static_cast<std::uint64_t>(pool_size)
                  : 0;
          for (std::uint64_t done = 0; done < mine;) {
            const std::uint64_t n = static_cast<std::uint64_t>(k) + done * static_cast<std::uint64_t>(pool_size);
            std::uint32_t idx = 0;
            if (s == 0) {
              // The producer: takes a free slot (blocks when every slot is in flight: lossless back-pressure).
              auto slot = rings[0][0]->pop_wait(1'000'000'000);
              if (!slot) continue;
              idx = *slot;
              pool[idx].seq = n;
              pool[idx].t_capture_ns = monotonic_ns();
            } else {
              auto got = ring(s, n).pop_wait(1'000'000'000);
              if (!got) continue;
              idx = *got;
            }
            run_steps(w, pool[idx], first, groups[static_cast<std::size_t>(s)]);
            if (last) {
              // A pool as the last stage: its workers take turns at the results and the one free-slot ring.
              std::unique_lock lock(finish_mutex, std::defer_lock);
              if (pool_size > 1) lock.lock();
              finish(pool[idx]);
              push(*rings[0][0], idx);
            } else {
              push(ring(s + 1, n), idx);
            }
            ++done;
          }
          cpu += rusage_cpu_ns(false) - c0;
        });
      }
    }
    warm.arrive_and_wait();
    t0 = monotonic_ns();
    for (auto& t : threads) t.join();
  }
  m.seconds = static_cast<double>(monotonic_ns() - t0) / 1e9;
  m.cpu_ns = cpu.load();
  return m;
}

// Longest-processing-time-first: each stage, heaviest first, onto the CPU with the least work so far.
std::vector<int> place_stages(const std::vector<int>& groups, const std::vector<Nanos>& step_work, int cpus) {
  std::vector<Nanos> stage_work;
  for (std::size_t g = 0, step = 0; g < groups.size(); ++g) {
    Nanos sum = 0;
    for (int k = 0; k < groups[g]; ++k) sum += step_work[step++];
    stage_work.push_back(sum);
  }
  std::vector<std::size_t> order(groups.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return stage_work[a] > stage_work[b]; });
  std::vector<Nanos> load(static_cast<std::size_t>(std::max(cpus, 1)), 0);
  std::vector<int> cpu(groups.size(), 0);
  for (const std::size_t st : order) {
    const auto least = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    cpu[st] = static_cast<int>(least);
    load[least] += stage_work[st];
  }
  return cpu;
}

std::string describe(const ShapeWorkload& w, const ShapeLayout& layout) {
  const std::vector<int>& groups = layout.groups;
  if (groups.size() == 1) return "single-thread loop";
  std::string s = std::to_string(groups.size()) + " stages: ";
  int step = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (g) s += " | ";
    for (int k = 0; k < groups[g]; ++k, ++step) {
      if (k) s += "+";
      s += w.steps[static_cast<std::size_t>(step)].name;
    }
    if (!layout.workers.empty() && layout.workers[g] > 1) s += " x" + std::to_string(layout.workers[g]);
  }
  return s;
}

}  // namespace

std::vector<ShapeResult> run_shape(const ShapeWorkload& w, const std::vector<ShapeLayout>& layouts,
                                   std::uint64_t frames) {
  std::vector<ShapeResult> out;
  run_layout(w, layouts.front(), std::min<std::uint64_t>(frames, 10), true);  // warm caches and allocations
  double loop_fps = 0;
  for (const auto& layout : layouts) {
    const std::vector<int>& groups = layout.groups;
    ShapeResult r;
    r.layout = describe(w, layout);
    r.stages = static_cast<int>(groups.size());
    const Measured sync = run_layout(w, layout, frames, true);
    const Measured free = run_layout(w, layout, frames, false);
    r.fps = static_cast<double>(frames) / free.seconds;
    if (groups.size() == 1) loop_fps = r.fps;
    r.fps_ratio = loop_fps > 0 ? r.fps / loop_fps : 0;
    r.e2e_p50 = pct(sync.e2e, 0.5);
    r.e2e_p99 = pct(sync.e2e, 0.99);
    r.e2e_max = *std::max_element(sync.e2e.begin(), sync.e2e.end());
    r.work_p50 = pct(sync.work, 0.5);
    r.overhead_p50 = pct(sync.overhead, 0.5);
    r.overhead_p99 = pct(sync.overhead, 0.99);
    r.overhead_pct = r.e2e_p50 ? 100.0 * static_cast<double>(r.overhead_p50) / static_cast<double>(r.e2e_p50) : 0;
    r.cpu_ms_per_frame = static_cast<double>(free.cpu_ns) / 1e6 / static_cast<double>(frames);
    for (std::size_t g = 0, step = 0; g < groups.size(); ++g) {
      Nanos sum = 0;
      for (int k = 0; k < groups[g]; ++k) sum += sync.step_work[step++];
      char b[32];
      std::snprintf(b, sizeof b, "%s%.2f", g ? " / " : "",
                    static_cast<double>(sum) / 1e6 / static_cast<double>(frames));
      r.stage_work += b;
    }
    if (groups.size() > 1 && layout.workers.empty()) {  // a worker pool is left to the scheduler
      const std::vector<int> cpus =
          place_stages(groups, sync.step_work, static_cast<int>(std::thread::hardware_concurrency()));
      const Measured pinned = run_layout(w, layout, frames, false, cpus);
      r.fps_pinned = static_cast<double>(frames) / pinned.seconds;
      r.fps_pinned_ratio = loop_fps > 0 ? r.fps_pinned / loop_fps : 0;
      for (std::size_t i = 0; i < cpus.size(); ++i) r.pinning += (i ? " | " : "") + std::to_string(cpus[i]);
    }
    std::fprintf(stderr, "  %-50s %.1f fps (x%.2f), e2e p50 %.2f ms, overhead p50 %.0f us (%.1f %%)\n",
                 r.layout.c_str(), r.fps, r.fps_ratio, static_cast<double>(r.e2e_p50) / 1e6,
                 static_cast<double>(r.overhead_p50) / 1e3, r.overhead_pct);
    out.push_back(r);
  }
  return out;
}

std::string markdown_shape(const ShapeWorkload& w, const std::vector<ShapeResult>& rows) {
  auto ms = [](Nanos ns) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", static_cast<double>(ns) / 1e6);
    return std::string(b);
  };
  std::string s = "Work: " + w.what + ".\n\n";
  s += "| layout | fps (free-running, lossless) | × loop | e2e p50 ms | p99 ms | max ms | stages' work p50 ms | "
       "overhead p50 µs | p99 µs | overhead % of e2e | CPU ms/frame | work per stage ms (mean) | pinned to CPUs | "
       "fps pinned | × loop pinned |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    char line[512];
    char pinned[96] = "- | - | -";
    if (!r.pinning.empty())
      std::snprintf(pinned, sizeof pinned, "%s | %.1f | %.2f", r.pinning.c_str(), r.fps_pinned, r.fps_pinned_ratio);
    std::snprintf(
        line, sizeof line, "| %s | %.1f | %.2f | %s | %s | %s | %s | %.0f | %.0f | %.1f %% | %.2f | %s | %s |\n",
        r.layout.c_str(), r.fps, r.fps_ratio, ms(r.e2e_p50).c_str(), ms(r.e2e_p99).c_str(), ms(r.e2e_max).c_str(),
        ms(r.work_p50).c_str(), static_cast<double>(r.overhead_p50) / 1e3, static_cast<double>(r.overhead_p99) / 1e3,
        r.overhead_pct, r.cpu_ms_per_frame, r.stage_work.c_str(), pinned);
    s += line;
  }
  return s;
}

}  // namespace rangesift::bench
