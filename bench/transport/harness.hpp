#pragma once
// Builds one pipeline (linear chain or parallel fan-out) over one transport, runs it, and summarises it.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bench/transport/components.hpp"

namespace rangesift::bench {

enum class Transport { ring, iox, tcp, mcast, mcast_mtu };
std::string_view to_string(Transport t) noexcept;
bool parse_transport(std::string_view s, Transport& out) noexcept;
// Threads for the ring, one process per component for the others.
bool uses_processes(Transport t) noexcept;

enum class Shape { linear, parallel };

struct RunConfig {
  Transport transport = Transport::ring;
  Shape shape = Shape::linear;
  int operators = 1;      // blur components: chain length (linear) or number of pipelines (parallel)
  int ops_per_stage = 1;  // blurs fused into one component
  ProducerConfig producer;
};

struct RunResult {
  RunConfig config;
  std::uint64_t produced = 0;
  double received_per_receiver = 0;  // mean over receivers
  double fps = 0;                    // at the receiver (mean over receivers)
  double dropped_per_receiver = 0;   // produced - received
  Nanos p50_ns = 0, p99_ns = 0, max_ns = 0, mean_ns = 0;
  double cpu_percent = 0;  // all components together, % of one core
  double cpu_ms_per_frame = 0;
  double duration_s = 0;
};

RunResult run_pipeline(const RunConfig& config);

// The stand-alone process of experiment 3: one thread copies the image and runs `ops` blurs, frame after frame.
struct StandaloneResult {
  Nanos p50_ns = 0, p99_ns = 0, max_ns = 0, mean_ns = 0;
  double cpu_ms_per_frame = 0;
};
StandaloneResult run_standalone(int ops, std::uint64_t frames);

// iceoryx needs a RouDi: use a running one, else start our own with a mempool for 230 KB chunks.
class RoudiGuard {
 public:
  explicit RoudiGuard(const std::string& work_dir);
  RoudiGuard(const RoudiGuard&) = delete;
  RoudiGuard& operator=(const RoudiGuard&) = delete;
  ~RoudiGuard();
  [[nodiscard]] bool started_own() const noexcept { return pid_ > 0; }

 private:
  int pid_ = -1;
};

}  // namespace rangesift::bench
