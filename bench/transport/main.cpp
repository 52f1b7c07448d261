// bench_transport: the thesis' chapter 5 experiments (transports, parallel pipelines, middleware overhead) on our
// transports, plus the product's answer (fused stages). One command regenerates the CSVs, the markdown tables
// and the PNG plots:  bench_transport --out DIR [--frames N] [--smoke] [--experiment linear|parallel|sync|all]
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench/transport/harness.hpp"
#include "bench/transport/report.hpp"
#include "bench/transport/shape.hpp"

using namespace rangesift;
using namespace rangesift::bench;

namespace {

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

const char* kPlots = R"(set terminal pngcairo size 800,500 noenhanced font ',10'
set key outside right
set xlabel 'blur operators'
set xtics 1
set grid
set style data linespoints
set output 'fig5_2_linear_fps.png'
set title 'Exp. 1: frame rate at receiver (producer 50 fps)'
set ylabel 'frames per second'
set yrange [0:55]
plot for [i=2:*] 'linear_fps.dat' using 1:i title columnheader(i)
set output 'fig5_3_linear_drops.png'
set title 'Exp. 1: frames dropped in the pipeline'
set ylabel 'dropped frames (% of produced)'
set yrange [0:*]
plot for [i=2:*] 'linear_drops.dat' using 1:i title columnheader(i)
set output 'fig5_4_linear_latency.png'
set title 'Exp. 1: latency of received frames (p50)'
set ylabel 'latency (ms)'
set logscale y
set yrange [*:*]
plot for [i=2:*] 'linear_latency.dat' using 1:i title columnheader(i)
unset logscale y
set output 'fig5_6_parallel_drops.png'
set title 'Exp. 2: frames dropped per receiver (parallel pipelines)'
set xlabel 'parallel pipelines (one blur each)'
set ylabel 'dropped frames (% of produced)'
set yrange [0:*]
plot for [i=2:*] 'parallel_drops.dat' using 1:i title columnheader(i)
set output 'fig5_7_parallel_latency.png'
set title 'Exp. 2: latency of received frames (p50)'
set ylabel 'latency (ms)'
set logscale y
set yrange [*:*]
plot for [i=2:*] 'parallel_latency.dat' using 1:i title columnheader(i)
unset logscale y
set output 'fig5_8_sync_latency.png'
set title 'Exp. 3: synchronous single frame: pipeline vs stand-alone (p50)'
set xlabel 'blur operators'
set ylabel 'latency (ms)'
set yrange [0:*]
plot for [i=2:*] 'sync_latency.dat' using 1:i title columnheader(i)
)";

double metric_fps(const RunResult& r) { return r.fps; }
double metric_drop_pct(const RunResult& r) {
  return r.produced ? 100.0 * r.dropped_per_receiver / static_cast<double>(r.produced) : 0;
}
double metric_p50_ms(const RunResult& r) { return static_cast<double>(r.p50_ns) / 1e6; }

void progress(const RunResult& r) {
  std::fprintf(stderr, "  %-9s n=%d fused=%d: %.1f fps, %.0f dropped, p50 %.0f us p99 %.0f us, CPU %.1f %%\n",
               std::string(to_string(r.config.transport)).c_str(), r.config.operators, r.config.ops_per_stage, r.fps,
               r.dropped_per_receiver, static_cast<double>(r.p50_ns) / 1e3, static_cast<double>(r.p99_ns) / 1e3,
               r.cpu_percent);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reproduces the thesis' chapter 5 transport experiments on rangesift's transports"};
  std::string out_dir = ".";
  std::string experiment = "all";
  std::vector<std::string> transport_names;
  std::uint64_t frames = 250;
  int max_ops = 5;
  bool smoke = false;
  app.add_option("--out", out_dir, "directory for CSV, markdown, gnuplot data and PNGs (created)");
  app.add_option("--experiment", experiment, "linear | parallel | sync | shape | all")
      ->check(CLI::IsMember({"linear", "parallel", "sync", "shape", "all"}));
  app.add_option("--transport", transport_names, "ring iceoryx tcp mcast mcast-mtu (default: all built)");
  app.add_option("--frames", frames, "frames per configuration (the thesis ran 50000)")->check(CLI::Range(10, 1000000));
  app.add_option("--max-operators", max_ops, "1..N blur operators")->check(CLI::Range(1, 5));
  app.add_flag("--smoke", smoke, "CI: 40 frames, up to 2 operators, no iceoryx unless asked");
  CLI11_PARSE(app, argc, argv);

  cv::setNumThreads(0);  // each component is single-threaded, as in the thesis; also fork-safe
  std::vector<Transport> transports;
  if (transport_names.empty()) {
    transports = {Transport::ring, Transport::tcp, Transport::mcast, Transport::mcast_mtu};
#ifdef RANGESIFT_BENCH_ICEORYX
    if (!smoke) transports.insert(transports.begin() + 1, Transport::iox);
#endif
  }
  for (const auto& n : transport_names) {
    Transport t;
    if (!parse_transport(n, t)) {
      std::fprintf(stderr, "bench_transport: --transport '%s' unknown (ring iceoryx tcp mcast mcast-mtu)\n", n.c_str());
      return 2;
    }
#ifndef RANGESIFT_BENCH_ICEORYX
    if (t == Transport::iox) {
      std::fprintf(stderr, "bench_transport: --transport iceoryx: this build has RANGESIFT_WITH_ICEORYX=OFF\n");
      return 2;
    }
#endif
    transports.push_back(t);
  }
  if (smoke) {
    frames = 40;
    max_ops = 2;
  }
  ::mkdir(out_dir.c_str(), 0755);
  const std::string load_before = load_average();

  try {
    bool need_roudi = false;
    for (Transport t : transports) need_roudi |= t == Transport::iox;
    std::unique_ptr<RoudiGuard> roudi;
    if (need_roudi) roudi = std::make_unique<RoudiGuard>(out_dir);

    std::ostringstream md;
    md << "## Part I — transports (thesis chapter 5)\n\n";
    md << "frames per configuration: " << frames << "; producer 50 fps; blur = cv::blur 5x5 on 320x240 RGB; "
       << "load average before: " << load_before << "\n\n";

    if (experiment == "linear" || experiment == "all") {
      std::fprintf(stderr, "experiment 1: linear pipelines\n");
      std::vector<RunResult> runs;
      for (Transport t : transports) {
        for (int n = 1; n <= max_ops; ++n) {
          RunConfig c;
          c.transport = t;
          c.operators = n;
          c.producer.frames = frames;
          runs.push_back(run_pipeline(c));
          progress(runs.back());
        }
      }
      // The product's answer: the same five blurs fused into one stage on the ring (one hop in, one out).
      RunConfig fused;
      fused.transport = Transport::ring;
      fused.operators = 1;
      fused.ops_per_stage = max_ops;
      fused.producer.frames = frames;
      const RunResult fused_run = run_pipeline(fused);
      progress(fused_run);
      write_runs_csv(out_dir + "/transport_linear.csv", runs);
      write_metric_table(out_dir + "/linear_fps.dat", runs, transports, max_ops, metric_fps);
      write_metric_table(out_dir + "/linear_drops.dat", runs, transports, max_ops, metric_drop_pct);
      write_metric_table(out_dir + "/linear_latency.dat", runs, transports, max_ops, metric_p50_ms);
      md << "### Experiment 1: linear pipeline of 1.." << max_ops << " blurs (figures 5.2-5.4)\n\n"
         << markdown_runs(runs) << "\nFused (all " << max_ops << " blurs in one ring stage):\n\n"
         << markdown_runs({fused_run}) << '\n';
    }
    if (experiment == "parallel" || experiment == "all") {
      std::fprintf(stderr, "experiment 2: parallel pipelines\n");
      std::vector<RunResult> runs;
      for (Transport t : transports) {
        for (int n = 1; n <= max_ops; ++n) {
          RunConfig c;
          c.transport = t;
          c.shape = Shape::parallel;
          c.operators = n;
          c.producer.frames = frames;
          runs.push_back(run_pipeline(c));
          progress(runs.back());
        }
      }
      write_runs_csv(out_dir + "/transport_parallel.csv", runs);
      write_metric_table(out_dir + "/parallel_drops.dat", runs, transports, max_ops, metric_drop_pct);
      write_metric_table(out_dir + "/parallel_latency.dat", runs, transports, max_ops, metric_p50_ms);
      md << "### Experiment 2: 1.." << max_ops << " parallel pipelines, one producer (figures 5.6-5.7)\n\n"
         << "Values per receiver (mean over receivers); latency percentiles pooled over receivers.\n\n"
         << markdown_runs(runs) << '\n';
    }
    if (experiment == "sync" || experiment == "all") {
      std::fprintf(stderr, "experiment 3: synchronous single frame vs stand-alone\n");
      std::vector<SyncRow> rows;
      std::vector<RunResult> for_plot;
      std::vector<Transport> plot_ts = transports;
      for (Transport t : transports) {
        for (int n = 1; n <= max_ops; ++n) {
          RunConfig c;
          c.transport = t;
          c.operators = n;
          c.producer.frames = frames;
          c.producer.synchronous = true;
          c.producer.drain_ns = 50'000'000;
          SyncRow row{run_pipeline(c), run_standalone(n, frames)};
          progress(row.pipeline);
          rows.push_back(row);
          for_plot.push_back(row.pipeline);
        }
      }
      // Fused: n blurs in one stage over the ring.
      for (int n = 1; n <= max_ops; ++n) {
        RunConfig c;
        c.transport = Transport::ring;
        c.operators = 1;
        c.ops_per_stage = n;
        c.producer.frames = frames;
        c.producer.synchronous = true;
        c.producer.drain_ns = 50'000'000;
        rows.push_back({run_pipeline(c), run_standalone(n, frames)});
        progress(rows.back().pipeline);
      }
      // The plot's "stand-alone" column: the same operators count, no transport.
      for (int n = 1; n <= max_ops; ++n) {
        RunResult s;
        s.config.transport = Transport::ring;
        s.config.operators = n;
        for (const auto& row : rows) {
          if (row.pipeline.config.ops_per_stage == 1 && row.pipeline.config.operators == n) {
            s.p50_ns = row.standalone.p50_ns;
          }
        }
        for_plot.push_back(s);
      }
      write_sync_csv(out_dir + "/transport_sync.csv", rows);
      {
        // Columns: each transport, then the stand-alone loop.
        std::vector<RunResult> pipelines(for_plot.begin(), for_plot.end() - max_ops);
        std::vector<RunResult> standalone(for_plot.end() - max_ops, for_plot.end());
        write_metric_table(out_dir + "/sync_latency_pipes.dat", pipelines, plot_ts, max_ops, metric_p50_ms);
        std::ifstream in(out_dir + "/sync_latency_pipes.dat");
        std::ofstream out(out_dir + "/sync_latency.dat");
        std::string line;
        int n = 0;
        while (std::getline(in, line)) {
          if (n == 0) {
            out << line << " stand-alone\n";
          } else {
            out << line << ' ' << static_cast<double>(standalone[static_cast<std::size_t>(n - 1)].p50_ns) / 1e6 << '\n';
          }
          ++n;
        }
      }
      md << "### Experiment 3: synchronous single-frame pipeline vs stand-alone loop (figure 5.8)\n\n"
         << "Overhead = (pipeline - stand-alone) / stand-alone, same run, same blurs; CPU summed over all "
            "components (user + system).\n\n"
         << markdown_sync(rows) << '\n';
    }
    if (experiment == "shape" || experiment == "all") {
      std::fprintf(stderr, "experiment 4: the product's pipeline shape (SIFT-sized work per stage)\n");
      std::vector<ShapeWorkload> workloads{stand_in_workload()};
#ifdef RANGESIFT_BENCH_REAL_SIFT
      workloads.push_back(real_sift_workload(RANGESIFT_SOURCE_DIR "/config/demo/graf.ppm"));
#endif
      const std::uint64_t shape_frames = smoke ? 10 : std::max<std::uint64_t>(frames / 2, 20);
      for (std::size_t wi = 0; wi < workloads.size(); ++wi) {
        const ShapeWorkload& w = workloads[wi];
        // The real stages cost about what the stand-in does (~20 ms CPU a frame); capped to keep a run short.
        const std::uint64_t n = wi == 0 ? shape_frames : std::min<std::uint64_t>(shape_frames, smoke ? 4 : 200);
        const auto rows = run_shape(w,
                                    {{{4}, {}},
                                     {{2, 2}, {}},
                                     {{2, 1, 1}, {}},
                                     {{1, 1, 1, 1}, {}},
                                     {{2, 2}, {1, 2}},
                                     {{2, 1, 1}, {1, 2, 1}},
                                     {{1, 1, 1, 1}, {1, 1, 2, 1}}},
                                    n);
        md << "### Experiment 4: stages sized so a hop is small against the work (the product's answer)\n\n"
           << "Same run, same work: the single-thread loop against 2-4 threads joined by lossless SpscRings. "
              "Latency: synchronous (one frame in flight), overhead = end-to-end minus the stages' own work, per "
              "frame. Throughput: free-running with stages+2 frames in flight; the rows marked x2 share the stage "
              "that holds sift between two threads as rangesiftd's SIFT workers do (2, 3 and 4 stages). "
           << n << " frames each.\n\n"
           << markdown_shape(w, rows) << '\n';
      }
    }
    md << "load average after: " << load_average() << "\n";
    {
      std::ofstream f(out_dir + "/transport.md");
      f << md.str();
      std::ofstream g(out_dir + "/transport_plots.gp");
      g << kPlots;
    }
    const bool plotted = experiment == "all" && render_plots(out_dir, "transport_plots.gp");
    std::printf("%s", md.str().c_str());
    if (smoke) {
      // CI: the run must have produced every output it promises (PNGs only where gnuplot exists).
      std::vector<std::string> expected = {"transport.md", "transport_plots.gp"};
      if (experiment == "linear" || experiment == "all") expected.push_back("transport_linear.csv");
      if (experiment == "parallel" || experiment == "all") expected.push_back("transport_parallel.csv");
      if (experiment == "sync" || experiment == "all") expected.push_back("transport_sync.csv");
      if (plotted) {
        for (const char* p : {"fig5_2_linear_fps.png", "fig5_3_linear_drops.png", "fig5_4_linear_latency.png",
                              "fig5_6_parallel_drops.png", "fig5_7_parallel_latency.png", "fig5_8_sync_latency.png"}) {
          expected.emplace_back(p);
        }
      }
      for (const auto& name : expected) {
        struct stat st {};
        if (::stat((out_dir + "/" + name).c_str(), &st) != 0 || st.st_size == 0) {
          std::fprintf(stderr, "bench_transport --smoke: %s/%s missing or empty\n", out_dir.c_str(), name.c_str());
          return 1;
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_transport: %s\n", e.what());
    return 1;
  }
  return 0;
}
