// Soak: rangesiftd on the synthetic demo with both cameras asking for 1000 fps (as fast as the machine renders), a
// freshest-frame segment->SIFT queue (the demo's), sampled every second: RSS, open fds, threads, and the status
// counters. After the warm-up, RSS may grow by less than 1 MiB, fds and threads stay constant, and only freshest-frame
// edges drop (the lossless search and broadcast inputs never do).
//
// CI: RANGESIFT_SOAK_SECONDS (default 32) of wall-clock time, the first RANGESIFT_SOAK_WARMUP_SECONDS (22) not judged.
// The long run, >= 10^6 frames through the whole pipeline: RANGESIFT_SOAK_FRAMES=1000000, with RANGESIFT_SOAK_SMALL=1
// (the colour camera at 176x144 like the range camera, every stage still on) and RANGESIFT_SOAK_NO_JITTER=1 so it
// takes well under an hour instead of hours at the demo's 640x480 (see README.md).
#include <algorithm>
#include <set>

#include "reliability.hpp"

namespace rangesift::test {
namespace {

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atol(v) : fallback;
}

struct Sample {
  double t_s = 0;
  ProcSample proc;
  double frames = 0;  // pairs through segmentation: frames that went through the whole pipeline
  double results = 0;
  double search_drops = 0, broadcast_drops = 0, segment_drops = 0;
};

TEST(Soak, MemoryFdsAndThreadsStayFlat) {
  const long seconds = env_long("RANGESIFT_SOAK_SECONDS", 32);
  const long frames_goal = env_long("RANGESIFT_SOAK_FRAMES", 0);
  // The wall-clock bound of a frame-count run (0: none): it then stops there and reports the frames it reached.
  const long max_seconds = env_long("RANGESIFT_SOAK_MAX_SECONDS", 0);
  // One period of the slowest poster (20 s in the demo scene, plus start-up): by then every segment size the scene
  // makes has been seen, so the SIFT workers' buffers have reached their largest size and later growth is not warm-up.
  const double warmup_s = static_cast<double>(env_long("RANGESIFT_SOAK_WARMUP_SECONDS", 22));

  DaemonRun run("soak", 7);
  run.env["RANGESIFT_LOG"] = "notice";
  std::string text = demo_text();
  text = std::regex_replace(text, std::regex("fps = 1[25]\n"), "fps = 1000\n");
  ASSERT_EQ(count_lines(text, "fps = 1000"), 2u);
  if (env_long("RANGESIFT_SOAK_NO_JITTER", 0) != 0) {
    // The demo's cameras jitter their frame times by +-2/3 ms, which caps a 1000 fps camera near 250-500 fps (a
    // late frame is not made up for): without it the cameras run as fast as the machine renders.
    text = std::regex_replace(text, std::regex("jitter_ms = [0-9]+"), "jitter_ms = 0");
    ASSERT_EQ(count_lines(text, "jitter_ms = 0"), 2u);
    std::printf("[ soak ] camera jitter off\n");
  }
  if (env_long("RANGESIFT_SOAK_SMALL", 0) != 0) {
    // The soak configuration: the colour camera at the range camera's 176x144 (same field of view, so the scene and
    // the pairing are the same, only coarser); capture, fusion, segmentation, rescale, SIFT, search and broadcast
    // all still run on every frame.
    text = std::regex_replace(text, std::regex("width = 640\nheight = 480\n"), "width = 176\nheight = 144\n");
    ASSERT_EQ(count_lines(text, "width = 176\nheight = 144\n"), 1u);
    std::printf("[ soak ] small frames: colour 176x144, range 176x144\n");
  }
  const std::string file = run.dir + "/soak.toml";
  write_file(file, text);
  Subprocess d({kDaemon, "--config", file}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();

  std::vector<Sample> samples;
  const Nanos t0 = monotonic_ns();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    ASSERT_TRUE(d.running()) << run.err();
    const std::string j = status(run.socket);
    Sample s;
    s.t_s = static_cast<double>(monotonic_ns() - t0) / 1e9;
    s.proc = sample_proc(d.pid());
    s.frames = stage_number(j, "segment", "cycles");
    s.results = json_number(j, "results");
    s.search_drops = stage_number(j, "search", "drops");
    s.broadcast_drops = stage_number(j, "broadcast", "drops");
    s.segment_drops = json_number(j, "segment_drops");
    samples.push_back(s);
    if (frames_goal > 0) {
      if (s.frames >= static_cast<double>(frames_goal)) break;
      if (max_seconds > 0 && s.t_s >= static_cast<double>(max_seconds)) {
        std::printf("[ soak ] wall-clock bound %ld s reached at %.0f of %ld frames\n", max_seconds, s.frames,
                    frames_goal);
        break;
      }
      if (samples.size() % 60 == 0) {
        std::printf("[ soak ] %.0f s: %.0f frames, RSS %.1f MiB\n", s.t_s, s.frames, s.proc.rss_kib / 1024);
        std::fflush(stdout);  // progress also when stdout is a file
      }
    } else if (s.t_s >= static_cast<double>(seconds)) {
      break;
    }
  }
  const std::string final_status = status(run.socket, "status");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(3000), 0);

  // After the warm-up.
  std::vector<Sample> steady;
  for (const auto& s : samples)
    if (s.t_s >= warmup_s) steady.push_back(s);
  ASSERT_GE(steady.size(), 3u);
  double rss_min = 1e18, rss_max = 0;
  std::set<int> fds, threads;
  for (const auto& s : steady) {
    rss_min = std::min(rss_min, s.proc.rss_kib);
    rss_max = std::max(rss_max, s.proc.rss_kib);
    fds.insert(s.proc.fds);
    threads.insert(s.proc.threads);
  }
  const Sample& first = steady.front();
  const Sample& last = steady.back();
  const double span_s = last.t_s - first.t_s;
  const double fps = (last.frames - first.frames) / span_s;
  const double growth_kib = rss_max - first.proc.rss_kib;
  std::printf(
      "\n[ soak ] %zu samples over %.0f s (warm-up %.0f s excluded), %.0f frames through the pipeline in total\n",
      samples.size(), samples.back().t_s, warmup_s, last.frames);
  std::printf("[ soak ] steady state: %.1f frames/s, %.1f results/s\n", fps, (last.results - first.results) / span_s);
  std::printf("[ soak ] RSS after warm-up %.0f KiB, min %.0f, max %.0f, last %.0f: growth %.0f KiB (limit 1024)\n",
              first.proc.rss_kib, rss_min, rss_max, last.proc.rss_kib, growth_kib);
  std::printf("[ soak ] open fds: %s; threads: %s\n",
              fds.size() == 1 ? std::to_string(*fds.begin()).c_str() : "CHANGED",
              threads.size() == 1 ? std::to_string(*threads.begin()).c_str() : "CHANGED");
  std::printf(
      "[ soak ] drops: segment->SIFT (freshest) %.0f; search input (lossless) %.0f; broadcast input "
      "(lossless) %.0f\n",
      last.segment_drops, last.search_drops, last.broadcast_drops);
  std::printf("[ soak ] per-second samples (t s, RSS KiB, fds, threads, frames):");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples.size() > 40 && i % (samples.size() / 40) != 0 && i + 1 != samples.size()) continue;
    const auto& s = samples[i];
    std::printf(" [%.0f %.0f %d %d %.0f]", s.t_s, s.proc.rss_kib, s.proc.fds, s.proc.threads, s.frames);
  }
  std::printf("\n%s\n", final_status.c_str());

  EXPECT_GT(fps, 5.0) << "the pipeline hardly ran";
  if (frames_goal > 0) {
    EXPECT_GE(last.frames, static_cast<double>(frames_goal)) << "the wall-clock bound came first";
  }
#if defined(__SANITIZE_ADDRESS__)
  // ASan keeps freed blocks in its quarantine (up to 256 MiB) and maps shadow memory as it goes: RSS says nothing
  // about the daemon there. fds, threads and drops still do.
  std::printf("[ soak ] ASan build: RSS growth not judged\n");
#else
  EXPECT_LT(growth_kib, 1024.0) << "RSS grew after the warm-up";
#endif
  EXPECT_EQ(fds.size(), 1u) << "open fds changed";
  EXPECT_EQ(threads.size(), 1u) << "thread count changed";
  EXPECT_EQ(last.search_drops, 0) << "the lossless SIFT->search edge dropped";
  EXPECT_EQ(last.broadcast_drops, 0) << "the lossless search->broadcast edge dropped";
  for (std::size_t i = 1; i < steady.size(); ++i)
    EXPECT_GT(steady[i].results, steady[i - 1].results) << "no results in the second before t=" << steady[i].t_s;
}

}  // namespace
}  // namespace rangesift::test
