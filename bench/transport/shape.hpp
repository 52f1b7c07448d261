#pragma once
// The product's answer to chapter 5: stages sized so that a hop is small against the work. A pipeline shaped
// like the product's (capture -> segment -> SIFT -> search, SIFT dominating) runs as one single-thread loop and as
// 2..4 threads joined by lossless SpscRings, in the same run; we report throughput against the loop and the
// middleware overhead = end-to-end latency minus the stages' own work, per frame.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "base/clock.hpp"

namespace rangesift::bench {

// What one frame carries through the stages (pre-allocated per slot: nothing is allocated per frame).
struct ShapeFrame;

struct WorkStep {
  std::string name;
  std::function<void(ShapeFrame&)> run;
};

// `what` says which work stands in for SIFT ("stand-in" or the real Sifter).
struct ShapeWorkload {
  std::string what;
  std::vector<WorkStep> steps;  // capture-copy first, in pipeline order
};
ShapeWorkload stand_in_workload();
// The real Sifter and exact search (builds with RANGESIFT_BENCH_REAL_SIFT, i.e. when the stages are in the tree).
ShapeWorkload real_sift_workload(const std::string& image_path);

struct ShapeResult {
  std::string layout;  // e.g. "loop", "2 stages: capture+segment | sift+search"
  int stages = 1;
  double fps = 0;                               // free-running, lossless
  double fps_ratio = 0;                         // to the loop in the same run
  Nanos e2e_p50 = 0, e2e_p99 = 0, e2e_max = 0;  // synchronous: one frame in flight
  Nanos work_p50 = 0;                           // sum of the stages' work, per frame
  Nanos overhead_p50 = 0, overhead_p99 = 0;     // e2e - work, per frame
  double overhead_pct = 0;                      // overhead_p50 / e2e_p50
  double cpu_ms_per_frame = 0;                  // free-running, all threads
  // Free-running again with each stage pinned to one CPU, as rangesiftd's per-stage `cpu =` does: stages placed
  // longest-work-first on the least-loaded CPU (work measured in the synchronous run). Empty for the loop.
  std::string pinning;     // e.g. "0 | 1 | 0"
  std::string stage_work;  // mean work per stage in the synchronous run, ms, e.g. "1.20 / 17.90"
  double fps_pinned = 0, fps_pinned_ratio = 0;
};

// `groups[i]` = how many consecutive steps stage i runs ({n} = the loop); `workers[i]` (optional) = threads sharing
// stage i's frames round-robin, as rangesiftd's SIFT workers do (neither the first nor the last stage, and never two
// pools side by side).
struct ShapeLayout {
  std::vector<int> groups;
  std::vector<int> workers;
};
std::vector<ShapeResult> run_shape(const ShapeWorkload& w, const std::vector<ShapeLayout>& layouts,
                                   std::uint64_t frames);

std::string markdown_shape(const ShapeWorkload& w, const std::vector<ShapeResult>& rows);

}  // namespace rangesift::bench
