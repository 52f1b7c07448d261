// rangesift-bench: the on-target benchmark. Runs the real daemon pipeline (the same Pipeline class rangesiftd runs)
// on the configured cameras (the synthetic source in the demo config) for a set duration, then reports per stage
// work p50/p99/max and period, queue drops, end-to-end capture->UDP latency p50/p99/max, results per second, CPU per
// thread and peak RSS, as a table or one JSON document. A budget file makes it exit 3 when a limit is exceeded.
//   rangesift-bench [--config FILE] [--recording FILE [--fast]] [--duration S] [--budget FILE] [--json] [--build-db]
//                   [--taps]
// --taps publishes on the iceoryx taps as rangesiftd does (a RouDi must run; RANGESIFT_ROUDI_CONFIG and
// RANGESIFT_TAP_INSTANCE as for the daemon), so a tap's cost on the pipeline is measured with or without consumers.
#include <dirent.h>
#include <sys/resource.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "config/toml_guard.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/scene.hpp"
#include "daemon/tap_bridge.hpp"
#include "db/builder.hpp"
#include "db/sift_params.hpp"
#include "record/reader.hpp"
#include "sift/sifter.hpp"

extern char** environ;

using namespace rangesift;

namespace {

struct ThreadCpu {
  std::string name;
  double cpu_ms = 0;
};

// Every thread of this process with its user+system CPU, from /proc/self/task/<tid>/stat.
std::vector<ThreadCpu> thread_cpu() {
  std::vector<ThreadCpu> out;
  DIR* d = ::opendir("/proc/self/task");
  if (!d) return out;
  const double tick_ms = 1000.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
  while (dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(std::string("/proc/self/task/") + e->d_name + "/stat");
    std::string line;
    std::getline(f, line);
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    ThreadCpu t;
    t.name = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    std::vector<std::string> fields;
    while (rest >> field) fields.push_back(field);
    // Fields after the name: state(0) ... utime(11) stime(12).
    if (fields.size() > 12) t.cpu_ms = (std::stod(fields[11]) + std::stod(fields[12])) * tick_ms;
    out.push_back(t);
  }
  ::closedir(d);
  return out;
}

double peak_rss_mb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double us(Nanos ns) { return static_cast<double>(ns) / 1e3; }

// Cycles per second from the median period between cycles (the stage's own rate).
double stage_fps(const daemon::StageView& s) {
  return s.perf.period.p50 > 0 ? 1e9 / static_cast<double>(s.perf.period.p50) : 0.0;
}

// A database of the scene's own posters (photograph as the reference image), for a board without one.
Status build_scene_database(const config::Config& cfg, const std::string& path) {
  sift::SiftOptions so;
  so.first_octave = cfg.sift.first_octave;
  so.octaves = cfg.sift.octaves;
  sift::Sifter sifter(so);
  const db::BuildParams bp = db::build_params_of(so);
  db::DatabaseBuilder b(so.octaves == 1 ? db::OctaveMode::single : db::OctaveMode::multi, 0.f, bp);
  for (const auto& obj : cfg.scene.objects) {
    auto img = daemon::read_ppm(obj.image);
    if (!img) return std::unexpected(img.error());
    sift::Features f;
    if (auto st = sifter.process(*img, f); !st) return st;
    db::NewObject o;
    o.name = obj.name;
    o.image_path = obj.image;
    o.width = img->cols;
    o.height = img->rows;
    o.descriptors = f.descriptors;
    for (const auto& k : f.keypoints) o.keypoints.push_back({k.x, k.y, k.sigma, k.angle});
    if (auto id = b.add(std::move(o)); !id) return std::unexpected(id.error());
  }
  return b.write(path);
}

// Replaces the configured cameras by playback cameras of `path`, one per colour and range stream, looping so the
// run can outlast the file. The rest of the configuration (stages, threads, database) stays as configured.
Status use_recording(config::Config& cfg, const std::string& path, bool fast) {
  auto reader = record::Reader::open(path);
  if (!reader) return std::unexpected(reader.error());
  std::vector<camera::CameraConfig> cameras;
  bool colour = false, range = false;
  for (const auto& s : (*reader)->header().streams) {
    if (s.role == record::StreamRole::other) continue;
    camera::CameraConfig c;
    c.role = s.role == record::StreamRole::colour ? camera::Role::colour : camera::Role::range;
    c.name = s.name.empty() ? record::to_string(s.role) : s.name;
    c.driver = camera::Driver::playback;
    c.device = path;
    c.settings.width = s.width;
    c.settings.height = s.height;
    c.range_unit_mm = s.range_unit_mm;
    c.range_invalid_high = s.range_invalid_high;
    c.options["stream"] = s.name;
    c.params["loop"] = 1;
    c.params["fast"] = fast ? 1 : 0;
    (c.role == camera::Role::colour ? colour : range) = true;
    cameras.push_back(std::move(c));
  }
  if (!colour || !range) return fail(Errc::bad_input, path + ": needs a colour and a range stream");
  cfg.cameras = std::move(cameras);
  return {};
}

struct Budget {
  std::map<std::string, std::map<std::string, double>> stage;  // stage -> {p50_ms, p99_ms, max_ms}
  std::map<std::string, double> e2e;                           // p50_ms, p99_ms, max_ms
  double min_fps = 0;
  double max_rss_mb = 0;
};

Result<Budget> load_budget(const std::string& path) {
  Budget b;
  auto parsed = config::parse_toml_file(path, "budget file");
  if (!parsed) return std::unexpected(parsed.error());
  const toml::table& t = *parsed;
  auto read_limits = [&](const toml::table& tab, const std::string& where,
                         std::map<std::string, double>& out) -> Status {
    for (const auto& [k, v] : tab) {
      const std::string key(k.str());
      if (key != "p50_ms" && key != "p99_ms" && key != "max_ms") {
        return fail(Errc::bad_input, path + ": [" + where + "] unknown key '" + key + "' (p50_ms, p99_ms, max_ms)");
      }
      auto d = v.value<double>();
      if (!d || *d <= 0) return fail(Errc::bad_input, path + ": [" + where + "] " + key + " must be a positive number");
      out[key] = *d;
    }
    return {};
  };
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key == "end_to_end" && v.is_table()) {
      if (auto st = read_limits(*v.as_table(), key, b.e2e); !st) return std::unexpected(st.error());
    } else if (key == "stage" && v.is_table()) {
      for (const auto& [sk, sv] : *v.as_table()) {
        if (!sv.is_table())
          return fail(Errc::bad_input, path + ": [stage." + std::string(sk.str()) + "] must be a table");
        if (auto st = read_limits(*sv.as_table(), "stage." + std::string(sk.str()), b.stage[std::string(sk.str())]);
            !st)
          return std::unexpected(st.error());
      }
    } else if (key == "min_fps") {
      b.min_fps = v.value<double>().value_or(-1);
      if (b.min_fps < 0) return fail(Errc::bad_input, path + ": min_fps must be a number >= 0");
    } else if (key == "max_rss_mb") {
      b.max_rss_mb = v.value<double>().value_or(-1);
      if (b.max_rss_mb <= 0) return fail(Errc::bad_input, path + ": max_rss_mb must be a positive number");
    } else {
      return fail(Errc::bad_input,
                  path + ": unknown key '" + key + "' (end_to_end, stage.<name>, min_fps, max_rss_mb)");
    }
  }
  return b;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"On-target benchmark: runs the rangesift pipeline for a while and reports stage and end-to-end timing"};
  std::string config_path = RANGESIFT_DEFAULT_CONFIG;
  std::string recording, budget_path, db_out;
  double duration_s = 10;
  bool json = false, build_db = false, fast = false, taps = false;
  app.add_option("--config", config_path, "daemon configuration (default: the demo, synthetic cameras)");
  app.add_option("--recording", recording, "replay a recording (looped) instead of the configured cameras");
  app.add_flag("--fast", fast, "with --recording: as fast as the pipeline takes pairs, not at the recorded timing");
  app.add_option("--duration", duration_s, "seconds to measure after start-up")->check(CLI::Range(0.5, 86400.0));
  app.add_option("--budget", budget_path, "TOML limits; exit 3 when one is exceeded")->check(CLI::ExistingFile);
  app.add_flag("--json", json, "one JSON document on stdout instead of the table");
  app.add_flag("--build-db", build_db,
               "build the database from the scene's photographs if the configured one is missing");
  app.add_option("--db-out", db_out, "where --build-db writes (default: next to the temp dir)");
  app.add_flag("--taps", taps,
               "publish on the iceoryx taps like rangesiftd (RouDi must run: RANGESIFT_ROUDI_CONFIG, "
               "RANGESIFT_TAP_INSTANCE)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = config::load_file(config_path, environ);
  if (!cfg) {
    std::fprintf(stderr, "rangesift-bench: %s\n", cfg.error().message().c_str());
    return 2;
  }
  if (!recording.empty()) {
    if (auto st = use_recording(*cfg, recording, fast); !st) {
      std::fprintf(stderr, "rangesift-bench: --recording %s\n", st.error().message().c_str());
      return 2;
    }
  }
  if (build_db && ::access(cfg->search.database.c_str(), R_OK) != 0) {
    const std::string path = db_out.empty() ? "/tmp/rangesift-bench-" + std::to_string(::getpid()) + ".rsdb" : db_out;
    if (auto st = build_scene_database(*cfg, path); !st) {
      std::fprintf(stderr, "rangesift-bench: building %s: %s\n", path.c_str(), st.error().message().c_str());
      return 2;
    }
    cfg->search.database = path;
  }
  std::optional<Budget> budget;
  if (!budget_path.empty()) {
    auto b = load_budget(budget_path);
    if (!b) {
      std::fprintf(stderr, "rangesift-bench: %s\n", b.error().message().c_str());
      return 2;
    }
    budget = *b;
  }

  std::optional<daemon::TapBridge> bridge;  // outlives the pipeline that calls it
  if (taps) {
    auto o = daemon::tap_options_from_env();
    o.enabled = true;
    bridge.emplace(*cfg, o);
  }
  auto pipeline = daemon::Pipeline::create(*cfg, bridge ? &*bridge : nullptr);
  if (!pipeline) {
    std::fprintf(stderr, "rangesift-bench: %s\n", pipeline.error().message().c_str());
    return 2;
  }
  if (bridge) {
    bridge->set_pipeline(pipeline->get());
    const Nanos attach_deadline = monotonic_ns() + 10'000'000'000;
    while (!bridge->sink().attached() && monotonic_ns() < attach_deadline) sleep_until_ns(monotonic_ns() + 20'000'000);
    if (!bridge->sink().attached()) {
      std::fprintf(stderr,
                   "rangesift-bench: --taps: the taps did not attach to RouDi within 10 s (is iox-roudi "
                   "running with the same config?)\n");
      return 2;
    }
  }
  if (auto st = (*pipeline)->start(); !st) {
    std::fprintf(stderr, "rangesift-bench: start: %s\n", st.error().message().c_str());
    return 2;
  }
  const Nanos startup_deadline = monotonic_ns() + ms_to_ns(static_cast<double>(cfg->daemon.startup_timeout_ms));
  while (!(*pipeline)->all_running() && monotonic_ns() < startup_deadline) sleep_until_ns(monotonic_ns() + 20'000'000);
  if (!(*pipeline)->all_running()) {
    std::fprintf(stderr, "rangesift-bench: stages never ran: %s\n", (*pipeline)->not_running().c_str());
    (*pipeline)->stop();
    return 2;
  }
  const auto cpu0 = thread_cpu();
  const auto totals0 = (*pipeline)->totals();
  const Nanos t0 = monotonic_ns();
  sleep_until_ns(t0 + static_cast<Nanos>(duration_s * 1e9));
  const double seconds = static_cast<double>(monotonic_ns() - t0) / 1e9;
  const auto stages = (*pipeline)->stages();
  const auto totals = (*pipeline)->totals();
  const auto cpu1 = thread_cpu();
  (*pipeline)->stop();

  std::map<std::string, double> cpu_by_thread;  // CPU ms during the measured window, by thread name
  for (const auto& t : cpu1) cpu_by_thread[t.name] += t.cpu_ms;
  for (const auto& t : cpu0) cpu_by_thread[t.name] -= t.cpu_ms;
  const double results_per_s = static_cast<double>(totals.results - totals0.results) / seconds;
  const double rss = peak_rss_mb();

  std::vector<std::string> violations;
  if (budget) {
    auto check = [&](const std::string& what, const std::map<std::string, double>& lim, const Percentiles& p) {
      const std::pair<const char*, Nanos> vals[] = {{"p50_ms", p.p50}, {"p99_ms", p.p99}, {"max_ms", p.max}};
      for (const auto& [k, v] : vals) {
        auto it = lim.find(k);
        if (it != lim.end() && ns_to_ms(v) > it->second) {
          char b[160];
          std::snprintf(b, sizeof b, "%s %s %.2f ms > budget %.2f ms", what.c_str(), k, ns_to_ms(v), it->second);
          violations.emplace_back(b);
        }
      }
    };
    check("end_to_end", budget->e2e, totals.latency);
    for (const auto& [name, lim] : budget->stage) {
      bool found = false;
      for (const auto& s : stages) {
        // "sift" also names the workers "sift-0", "sift-1", ...: each must meet the budget.
        if (s.name == name || s.name.rfind(name + "-", 0) == 0) {
          check("stage " + name, lim, s.perf.work);
          found = true;
        }
      }
      if (!found) violations.push_back("budget names stage '" + name + "', which this pipeline does not have");
    }
    if (budget->min_fps > 0 && results_per_s < budget->min_fps) {
      violations.push_back("results/s " + std::to_string(results_per_s) + " < min_fps " +
                           std::to_string(budget->min_fps));
    }
    if (budget->max_rss_mb > 0 && rss > budget->max_rss_mb) {
      violations.push_back("peak RSS " + std::to_string(rss) + " MB > max_rss_mb " +
                           std::to_string(budget->max_rss_mb));
    }
  }

  if (json) {
    std::printf("{\n  \"config\": \"%s\",\n  \"duration_s\": %.2f,\n  \"taps\": %s,\n  \"stages\": [\n",
                json_escape(config_path).c_str(), seconds, taps ? "true" : "false");
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const auto& s = stages[i];
      std::printf(
          "    {\"name\": \"%s\", \"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, \"period_p50\": %.1f, "
          "\"fps\": %.2f, \"cycles\": %llu, \"drops\": %llu}%s\n",
          json_escape(s.name).c_str(), us(s.perf.work.p50), us(s.perf.work.p99), us(s.perf.work.max),
          us(s.perf.period.p50), stage_fps(s), static_cast<unsigned long long>(s.perf.cycles),
          static_cast<unsigned long long>(s.perf.drops + s.queue_drops), i + 1 < stages.size() ? "," : "");
    }
    std::printf("  ],\n  \"end_to_end\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, \"samples\": %u},\n",
                us(totals.latency.p50), us(totals.latency.p99), us(totals.latency.max), totals.latency.samples);
    std::printf("  \"results_per_s\": %.2f,\n  \"segment_drops\": %llu,\n  \"send_failures\": %llu,\n", results_per_s,
                static_cast<unsigned long long>(totals.segment_drops),
                static_cast<unsigned long long>(totals.send_failures));
    std::printf("  \"cpu_percent_by_thread\": {");
    bool first = true;
    for (const auto& [name, ms] : cpu_by_thread) {
      std::printf("%s\"%s\": %.1f", first ? "" : ", ", json_escape(name).c_str(), ms / 10.0 / seconds);
      first = false;
    }
    std::printf("},\n  \"peak_rss_mb\": %.1f,\n  \"budget_violations\": [", rss);
    for (std::size_t i = 0; i < violations.size(); ++i) {
      std::printf("%s\"%s\"", i ? ", " : "", json_escape(violations[i]).c_str());
    }
    std::printf("]\n}\n");
  } else {
    std::printf("rangesift-bench: %s, %.1f s\n\n", config_path.c_str(), seconds);
    std::printf("%-12s %10s %10s %10s %10s %8s %10s %8s\n", "stage", "work p50", "p99", "max", "period p50", "fps",
                "cycles", "drops");
    for (const auto& s : stages) {
      std::printf("%-12s %8.2fms %8.2fms %8.2fms %8.2fms %8.1f %10llu %8llu\n", s.name.c_str(),
                  ns_to_ms(s.perf.work.p50), ns_to_ms(s.perf.work.p99), ns_to_ms(s.perf.work.max),
                  ns_to_ms(s.perf.period.p50), stage_fps(s), static_cast<unsigned long long>(s.perf.cycles),
                  static_cast<unsigned long long>(s.perf.drops + s.queue_drops));
    }
    std::printf("\nend to end (capture -> UDP): p50 %.2f ms, p99 %.2f ms, max %.2f ms (%u samples)\n",
                ns_to_ms(totals.latency.p50), ns_to_ms(totals.latency.p99), ns_to_ms(totals.latency.max),
                totals.latency.samples);
    std::printf("results: %.1f /s, segment drops %llu, send failures %llu, peak RSS %.1f MB\n", results_per_s,
                static_cast<unsigned long long>(totals.segment_drops),
                static_cast<unsigned long long>(totals.send_failures), rss);
    std::printf("CPU %% of one core by thread:");
    for (const auto& [name, ms] : cpu_by_thread) std::printf(" %s=%.1f", name.c_str(), ms / 10.0 / seconds);
    std::printf("\n");
    for (const auto& v : violations) std::printf("BUDGET EXCEEDED: %s\n", v.c_str());
  }
  return violations.empty() ? 0 : 3;
}
