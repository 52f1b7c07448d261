#include "daemon/status_report.hpp"

#include <cstdio>

namespace rangesift::daemon {
namespace {

void append(std::string& out, const char* fmt, auto... args) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof buf, fmt, args...);
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)));
}

double ms(Nanos ns) { return ns_to_ms(ns); }

}  // namespace

std::string format_table(const std::vector<StageView>& stages, const PipelineTotals& t, const config::RuntimeParams& p,
                         std::uint64_t pets) {
  std::string out;
  append(out, "%-12s %7s %9s %9s %9s %10s %10s %8s %9s %9s\n", "stage", "fps", "work p50", "work p99", "work max",
         "period p50", "cycles", "drops", "queue", "age ms");
  for (const auto& s : stages) {
    char queue[32] = "-";
    if (s.queue_capacity > 0) std::snprintf(queue, sizeof queue, "%zu/%zu", s.queue_size, s.queue_capacity);
    append(out, "%-12s %7.1f %9.2f %9.2f %9.2f %10.2f %10llu %8llu %9s %9.0f\n", s.name.c_str(), s.perf.fps,
           ms(s.perf.work.p50), ms(s.perf.work.p99), ms(s.perf.work.max), ms(s.perf.period.p50),
           static_cast<unsigned long long>(s.perf.cycles),
           static_cast<unsigned long long>(s.queue_drops + s.perf.drops), queue, s.age_ns < 0 ? -1.0 : ms(s.age_ns));
  }
  append(out, "results %llu, send failures %llu, segment drops %llu, watchdog pings %llu\n",
         static_cast<unsigned long long>(t.results), static_cast<unsigned long long>(t.send_failures),
         static_cast<unsigned long long>(t.segment_drops), static_cast<unsigned long long>(pets));
  append(out, "latency capture->publish ms: p50 %.2f p99 %.2f max %.2f (%u samples)\n", ms(t.latency.p50),
         ms(t.latency.p99), ms(t.latency.max), t.latency.samples);
  if (const OffloadTotals& o = t.offload; o.workers > 0 || o.sent > 0) {
    append(out, "offload: %llu workers live, %llu sent, %llu answered, %llu re-sent, %llu on board, %llu duplicates\n",
           static_cast<unsigned long long>(o.workers), static_cast<unsigned long long>(o.sent),
           static_cast<unsigned long long>(o.results), static_cast<unsigned long long>(o.resent),
           static_cast<unsigned long long>(o.local), static_cast<unsigned long long>(o.duplicates));
  }
  if (t.accuracy.segments > 0) {
    append(out, "ground truth: %llu/%llu segments right (%.1f %%), %llu/%llu object segments right\n",
           static_cast<unsigned long long>(t.accuracy.right), static_cast<unsigned long long>(t.accuracy.segments),
           100.0 * static_cast<double>(t.accuracy.right) / static_cast<double>(t.accuracy.segments),
           static_cast<unsigned long long>(t.accuracy.objects_right),
           static_cast<unsigned long long>(t.accuracy.objects));
  }
  append(out,
         "runtime params (generation %u): bins %d, reference distance %.0f mm, octaves %d, cutoff %d, min votes %d\n",
         t.params_generation, p.bins, p.reference_distance_mm, p.octaves, p.cutoff, p.min_votes);
  return out;
}

std::string format_json(const std::vector<StageView>& stages, const PipelineTotals& t, const config::RuntimeParams& p,
                        std::uint64_t pets) {
  std::string out = "{\"stages\":[";
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const auto& s = stages[i];
    append(
        out,
        "%s{\"name\":\"%s\",\"source\":%s,\"fps\":%.2f,\"work_p50_ms\":%.3f,\"work_p99_ms\":%.3f,\"work_max_ms\":%.3f,"
        "\"cycles\":%llu,\"drops\":%llu,\"queue\":%zu,\"queue_capacity\":%zu,\"age_ms\":%.1f}",
        i ? "," : "", s.name.c_str(), s.source ? "true" : "false", s.perf.fps, ms(s.perf.work.p50), ms(s.perf.work.p99),
        ms(s.perf.work.max), static_cast<unsigned long long>(s.perf.cycles),
        static_cast<unsigned long long>(s.queue_drops + s.perf.drops), s.queue_size, s.queue_capacity,
        s.age_ns < 0 ? -1.0 : ms(s.age_ns));
  }
  append(out, "],\"results\":%llu,\"send_failures\":%llu,\"segment_drops\":%llu,\"watchdog_pings\":%llu,",
         static_cast<unsigned long long>(t.results), static_cast<unsigned long long>(t.send_failures),
         static_cast<unsigned long long>(t.segment_drops), static_cast<unsigned long long>(pets));
  append(out, "\"dds_published\":%llu,\"dds_failures\":%llu,", static_cast<unsigned long long>(t.dds_published),
         static_cast<unsigned long long>(t.dds_failures));
  const OffloadTotals& o = t.offload;
  append(out,
         "\"offload_workers\":%llu,\"offload_sent\":%llu,\"offload_results\":%llu,\"offload_resent\":%llu,"
         "\"offload_local\":%llu,\"offload_duplicates\":%llu,\"offload_send_failures\":%llu,",
         static_cast<unsigned long long>(o.workers), static_cast<unsigned long long>(o.sent),
         static_cast<unsigned long long>(o.results), static_cast<unsigned long long>(o.resent),
         static_cast<unsigned long long>(o.local), static_cast<unsigned long long>(o.duplicates),
         static_cast<unsigned long long>(o.send_failures));
  append(out, "\"latency_p50_ms\":%.3f,\"latency_p99_ms\":%.3f,\"latency_max_ms\":%.3f,", ms(t.latency.p50),
         ms(t.latency.p99), ms(t.latency.max));
  append(out, "\"gt_segments\":%llu,\"gt_right\":%llu,\"gt_objects\":%llu,\"gt_objects_right\":%llu,",
         static_cast<unsigned long long>(t.accuracy.segments), static_cast<unsigned long long>(t.accuracy.right),
         static_cast<unsigned long long>(t.accuracy.objects),
         static_cast<unsigned long long>(t.accuracy.objects_right));
  append(out,
         "\"params\":{\"generation\":%u,\"bins\":%d,\"reference_distance_mm\":%.1f,\"octaves\":%d,\"cutoff\":%d,"
         "\"min_votes\":%d}}\n",
         t.params_generation, p.bins, p.reference_distance_mm, p.octaves, p.cutoff, p.min_votes);
  return out;
}

}  // namespace rangesift::daemon
