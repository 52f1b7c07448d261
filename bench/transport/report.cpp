#include "bench/transport/report.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace rangesift::bench {
namespace {

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double us(Nanos ns) { return static_cast<double>(ns) / 1e3; }

}  // namespace

void write_runs_csv(const std::string& path, const std::vector<RunResult>& runs) {
  auto f = open_out(path);
  f << "shape,transport,operators,ops_per_stage,produced,received_per_receiver,fps,dropped_per_receiver,"
       "latency_p50_us,latency_p99_us,latency_max_us,latency_mean_us,cpu_percent,cpu_ms_per_frame\n";
  for (const auto& r : runs) {
    f << (r.config.shape == Shape::linear ? "linear" : "parallel") << ',' << to_string(r.config.transport) << ','
      << r.config.operators << ',' << r.config.ops_per_stage << ',' << r.produced << ',' << r.received_per_receiver
      << ',' << fmt("%.2f", r.fps) << ',' << r.dropped_per_receiver << ',' << fmt("%.1f", us(r.p50_ns)) << ','
      << fmt("%.1f", us(r.p99_ns)) << ',' << fmt("%.1f", us(r.max_ns)) << ',' << fmt("%.1f", us(r.mean_ns)) << ','
      << fmt("%.1f", r.cpu_percent) << ',' << fmt("%.3f", r.cpu_ms_per_frame) << '\n';
  }
}

void write_sync_csv(const std::string& path, const std::vector<SyncRow>& rows) {
  auto f = open_out(path);
  f << "transport,operators,ops_per_stage,frames,pipeline_p50_us,pipeline_p99_us,pipeline_max_us,"
       "standalone_p50_us,standalone_p99_us,standalone_max_us,latency_overhead_pct,pipeline_cpu_ms_per_frame,"
       "standalone_cpu_ms_per_frame,cpu_overhead_pct\n";
  for (const auto& row : rows) {
    const auto& p = row.pipeline;
    const auto& s = row.standalone;
    const double lat_over =
        s.p50_ns ? 100.0 * static_cast<double>(p.p50_ns - s.p50_ns) / static_cast<double>(s.p50_ns) : 0;
    const double cpu_over =
        s.cpu_ms_per_frame > 0 ? 100.0 * (p.cpu_ms_per_frame - s.cpu_ms_per_frame) / s.cpu_ms_per_frame : 0;
    f << to_string(p.config.transport) << ',' << p.config.operators << ',' << p.config.ops_per_stage << ','
      << p.received_per_receiver << ',' << fmt("%.1f", us(p.p50_ns)) << ',' << fmt("%.1f", us(p.p99_ns)) << ','
      << fmt("%.1f", us(p.max_ns)) << ',' << fmt("%.1f", us(s.p50_ns)) << ',' << fmt("%.1f", us(s.p99_ns)) << ','
      << fmt("%.1f", us(s.max_ns)) << ',' << fmt("%.0f", lat_over) << ',' << fmt("%.3f", p.cpu_ms_per_frame) << ','
      << fmt("%.3f", s.cpu_ms_per_frame) << ',' << fmt("%.0f", cpu_over) << '\n';
  }
}

void write_metric_table(const std::string& path, const std::vector<RunResult>& runs, const std::vector<Transport>& ts,
                        int max_ops, double (*metric)(const RunResult&)) {
  auto f = open_out(path);
  f << "operators";
  for (Transport t : ts) f << ' ' << to_string(t);
  f << '\n';
  for (int n = 1; n <= max_ops; ++n) {
    f << n;
    for (Transport t : ts) {
      const RunResult* hit = nullptr;
      for (const auto& r : runs) {
        if (r.config.transport == t && r.config.operators == n) hit = &r;
      }
      if (hit) {
        f << ' ' << metric(*hit);
      } else {
        f << " NaN";
      }
    }
    f << '\n';
  }
}

bool render_plots(const std::string& dir, const std::string& script) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    std::fprintf(stderr, "bench: gnuplot not installed: data and script written to %s, no PNGs\n", dir.c_str());
    return false;
  }
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + script + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench: gnuplot failed on %s/%s\n", dir.c_str(), script.c_str());
    return false;
  }
  return true;
}

std::string markdown_runs(const std::vector<RunResult>& runs) {
  std::string s =
      "| transport | operators | fused/stage | fps at receiver | dropped | latency p50 µs | p99 µs | max µs | CPU % "
      "(one core) | CPU ms/frame |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    s += "| " + std::string(to_string(r.config.transport)) + " | " + std::to_string(r.config.operators) + " | " +
         std::to_string(r.config.ops_per_stage) + " | " + fmt("%.1f", r.fps) + " | " +
         fmt("%.1f", r.dropped_per_receiver) + " | " + fmt("%.0f", us(r.p50_ns)) + " | " + fmt("%.0f", us(r.p99_ns)) +
         " | " + fmt("%.0f", us(r.max_ns)) + " | " + fmt("%.1f", r.cpu_percent) + " | " +
         fmt("%.3f", r.cpu_ms_per_frame) + " |\n";
  }
  return s;
}

std::string markdown_sync(const std::vector<SyncRow>& rows) {
  std::string s =
      "| transport | blurs | fused/stage | pipeline p50 µs | stand-alone p50 µs | latency overhead | pipeline CPU "
      "ms/frame | stand-alone CPU ms/frame | CPU overhead |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : rows) {
    const auto& p = row.pipeline;
    const auto& a = row.standalone;
    const double lat = a.p50_ns ? 100.0 * static_cast<double>(p.p50_ns - a.p50_ns) / static_cast<double>(a.p50_ns) : 0;
    const double cpu =
        a.cpu_ms_per_frame > 0 ? 100.0 * (p.cpu_ms_per_frame - a.cpu_ms_per_frame) / a.cpu_ms_per_frame : 0;
    s += "| " + std::string(to_string(p.config.transport)) + " | " +
         std::to_string(p.config.operators * p.config.ops_per_stage) + " | " + std::to_string(p.config.ops_per_stage) +
         " | " + fmt("%.0f", us(p.p50_ns)) + " | " + fmt("%.0f", us(a.p50_ns)) + " | " + fmt("%+.0f %%", lat) + " | " +
         fmt("%.3f", p.cpu_ms_per_frame) + " | " + fmt("%.3f", a.cpu_ms_per_frame) + " | " + fmt("%+.0f %%", cpu) +
         " |\n";
  }
  return s;
}

}  // namespace rangesift::bench
