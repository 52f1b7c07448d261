#pragma once
// One record per pipeline stage: its PerfCounter (work, period, heartbeat) and its input edge, read by the
// watchdog, STATUS= and the status socket.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "base/perf_counter.hpp"

namespace rangesift::daemon {

struct StageRecord {
  std::string name;
  bool source = false;  // a camera: its heartbeat is "a frame arrived", not "the loop ran"
  PerfCounter perf;
  // The stage's input edge (none for sources): depth and evictions/refusals.
  std::function<std::size_t()> queue_size;
  std::size_t queue_capacity = 0;
  std::function<std::uint64_t()> queue_drops;
  // Cycle rate over the last second or so (the median period misleads for bursty stages such as SIFT workers).
  std::atomic<std::uint64_t> rate_cycles{0};
  std::atomic<Nanos> rate_since_ns{0};
  std::atomic<double> rate_hz{0};
};

struct StageView {
  std::string name;
  bool source = false;
  PerfSnapshot perf;
  std::size_t queue_size = 0, queue_capacity = 0;
  std::uint64_t queue_drops = 0;
  Nanos age_ns = -1;  // since the last heartbeat; -1 = never ran
};

}  // namespace rangesift::daemon
