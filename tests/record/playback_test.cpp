// Playback camera: file order kept across two cameras, as-fast-as-possible vs real time (behaviourally, with
// generous bounds), looping, and a damaged file playing up to its last good record.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <optional>
#include <thread>

#include "record/playback_camera.hpp"
#include "record/reader.hpp"
#include "record_test_util.hpp"

namespace rangesift::record {
namespace {

using namespace testing;

camera::CameraConfig playback_config(const std::string& path, camera::Role role, bool fast, bool loop = false) {
  camera::CameraConfig c;
  c.name = role == camera::Role::colour ? "colour" : "range";
  c.role = role;
  c.driver = camera::Driver::playback;
  c.device = path;
  c.params["fast"] = fast ? 1 : 0;
  c.params["loop"] = loop ? 1 : 0;
  return c;
}

struct Played {
  std::vector<std::pair<std::string, std::uint64_t>> order;  // (camera, frame id) in delivery order
  std::map<std::string, std::vector<Nanos>> capture;         // per camera, capture times
  Nanos elapsed_ns = 0;
  std::uint64_t ended = 0;
};

// Two threads, one per camera, as the daemon runs them; `n` frames per camera.
Played play(const std::string& path, bool fast, int n, bool loop = false) {
  PlaybackSessions sessions;
  auto colour = sessions.make_camera(playback_config(path, camera::Role::colour, fast, loop), 0);
  auto range = sessions.make_camera(playback_config(path, camera::Role::range, fast, loop), 1);
  EXPECT_TRUE(colour && range);
  FramePool pool("test", 8, 64 * 64 * 4);
  std::mutex m;
  Played out;
  const Nanos t0 = monotonic_ns();
  auto run = [&](camera::Camera& cam) {
    EXPECT_TRUE(cam.open());
    EXPECT_TRUE(cam.start());
    int got = 0;
    int idle = 0;
    while (got < n && idle < 20) {
      auto f = cam.dequeue(pool, 50'000'000);
      if (!f) {
        ++idle;
        continue;
      }
      ++got;
      std::lock_guard lock(m);
      out.order.emplace_back(std::string(cam.name()), f->meta().frame_id);
      out.capture[std::string(cam.name())].push_back(f->meta().t_capture_ns);
    }
  };
  std::thread a(run, std::ref(**colour));
  std::thread b(run, std::ref(**range));
  a.join();
  b.join();
  out.elapsed_ns = monotonic_ns() - t0;
  return out;
}

TEST(Playback, FastModeKeepsFileOrderAcrossCameras) {
  const auto path = temp_path("play_fast.rsrec");
  write_recording(path, 30, {}, 40'000'000);  // 30 pairs at 25 fps = 1.2 s of recorded time
  const auto p = play(path, /*fast=*/true, 30);
  ASSERT_EQ(p.order.size(), 60u);
  std::map<std::string, std::uint64_t> next;
  for (const auto& [cam, id] : p.order) EXPECT_EQ(id, next[cam]++) << cam;
  // Recorded timing is kept in the timestamps: 40 ms between pairs, range 1 us after its colour frame.
  const auto& c = p.capture.at("colour");
  const auto& r = p.capture.at("range");
  ASSERT_EQ(c.size(), 30u);
  ASSERT_EQ(r.size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_EQ(r[i] - c[i], 1000) << i;
    if (i > 0) {
      EXPECT_EQ(c[i] - c[i - 1], 40'000'000) << i;
    }
  }
  EXPECT_LT(p.elapsed_ns, 1'000'000'000) << "as fast as possible took longer than the recorded 1.2 s";
}

TEST(Playback, PacedFastModeStartsAPairOnlyOnceThePipelineFinishedTheOnesBefore) {
  const auto path = temp_path("play_paced.rsrec");
  write_recording(path, 3, {}, 40'000'000);
  auto session = PlaybackSession::open(path, {.real_time = false});
  ASSERT_TRUE(session);
  PlaybackCamera colour(*session, 0, "colour", 0);
  PlaybackCamera range(*session, 1, "range", 1);
  std::atomic<std::uint64_t> finished{0};  // what the pipeline says it has finished
  std::uint64_t asked = 0;
  (*session)->set_pacing(
      [&](std::uint64_t pairs) {
        asked = pairs;
        return finished.load() >= pairs;
      },
      300'000'000);
  FramePool pool("test", 8, 64 * 64 * 4);
  ASSERT_TRUE(colour.start() && range.start());
  ASSERT_TRUE(colour.dequeue(pool, 20'000'000));  // pair 0 needs nothing before it
  ASSERT_TRUE(range.dequeue(pool, 20'000'000));   // completes pair 0: no wait
  EXPECT_FALSE(colour.dequeue(pool, 20'000'000)) << "pair 1 started before pair 0 was through";
  EXPECT_EQ(asked, 1u);
  finished = 1;
  auto c1 = colour.dequeue(pool, 20'000'000);
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->meta().frame_id, 1u);
  ASSERT_TRUE(range.dequeue(pool, 20'000'000));
  // A pair the pipeline never finishes (say the fuser rejected it) is given up after the limit, once.
  const Nanos t0 = monotonic_ns();
  std::optional<PooledBuffer> c2;
  while (!c2 && monotonic_ns() - t0 < 2'000'000'000) {
    auto f = colour.dequeue(pool, 50'000'000);
    if (f) c2 = std::move(*f);
  }
  ASSERT_TRUE(c2) << "pacing never gave up";
  EXPECT_GE(monotonic_ns() - t0, 250'000'000);
  EXPECT_EQ(c2->meta().frame_id, 2u);
}

TEST(Playback, RealTimeHonoursRecordedTiming) {
  const auto path = temp_path("play_rt.rsrec");
  write_recording(path, 15, {}, 40'000'000);  // 14 gaps of 40 ms = 560 ms
  const auto p = play(path, /*fast=*/false, 15);
  ASSERT_EQ(p.order.size(), 30u);
  EXPECT_GE(p.elapsed_ns, 500'000'000);
  EXPECT_LT(p.elapsed_ns, 5'000'000'000);
}

TEST(Playback, TimestampsFollowTheRecordingAndLoopKeepsThemRising) {
  const auto path = temp_path("play_loop.rsrec");
  write_recording(path, 3, {}, 10'000'000);
  auto session = PlaybackSession::open(path, {.real_time = false, .loop = true});
  ASSERT_TRUE(session);
  PlaybackCamera cam(*session, 0, "colour", 0);
  (*session)->claim(1);  // a range camera exists but is never dequeued: its records hold the colour camera back
  FramePool pool("test", 4, 64 * 64 * 4);
  ASSERT_TRUE(cam.start());
  auto f = cam.dequeue(pool, 20'000'000);
  ASSERT_TRUE(f);
  EXPECT_FALSE(cam.dequeue(pool, 20'000'000));  // the range record is next
  EXPECT_EQ(cam.stats().timeouts, 1u);

  auto solo = PlaybackSession::open(path, {.real_time = false, .loop = true});
  ASSERT_TRUE(solo);
  PlaybackCamera only(*solo, 0, "colour", 0);
  ASSERT_TRUE(only.start());
  Nanos last = 0;
  std::vector<std::uint64_t> ids;
  for (int i = 0; i < 7; ++i) {
    auto g = only.dequeue(pool, 20'000'000);
    ASSERT_TRUE(g) << g.error().message();
    EXPECT_GT(g->meta().t_capture_ns, last);
    if (last != 0) {
      EXPECT_EQ(g->meta().t_capture_ns - last, 10'000'000);
    }
    last = g->meta().t_capture_ns;
    ids.push_back(g->meta().frame_id);
    EXPECT_EQ(g->meta().width, 32);
    EXPECT_EQ(g->meta().stride, 96);
  }
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{0, 1, 2, 0, 1, 2, 0}));
  EXPECT_EQ((*solo)->loops(), 2u);
}

TEST(Playback, DamagedRecordingPlaysUpToTheLastGoodRecordThenIdles) {
  const auto path = temp_path("play_damaged.rsrec");
  write_recording(path, 5);
  auto bytes = read_bytes(path);
  ASSERT_GT(bytes.size(), 1000u);
  bytes.erase(bytes.end() - 1000, bytes.end());  // cuts into record 9 (the last range record)
  write_bytes(path, bytes);
  auto session = PlaybackSession::open(path, {.real_time = false});
  ASSERT_TRUE(session);
  PlaybackCamera cam(*session, 0, "colour", 0);
  ASSERT_TRUE(cam.start());
  FramePool pool("test", 4, 64 * 64 * 4);
  int got = 0;
  for (int i = 0; i < 8; ++i) got += cam.dequeue(pool, 5'000'000).has_value() ? 1 : 0;
  EXPECT_EQ(got, 5);
  EXPECT_TRUE((*session)->finished());
  EXPECT_NE((*session)->end_message().find("record 9"), std::string::npos) << (*session)->end_message();
}

TEST(Playback, ConfigErrorsNameTheCameraAndFile) {
  const auto path = temp_path("play_cfg.rsrec");
  write_recording(path, 1);
  PlaybackSessions sessions;
  auto cfg = playback_config(path, camera::Role::colour, true);
  cfg.options["stream"] = "nope";
  auto c = sessions.make_camera(cfg, 0);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().what().find("stream 'nope'"), std::string::npos) << c.error().what();
  auto missing = sessions.make_camera(playback_config(temp_path("missing.rsrec"), camera::Role::colour, true), 0);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("missing.rsrec"), std::string::npos);
  auto ok = sessions.make_camera(playback_config(path, camera::Role::colour, true), 0);
  ASSERT_TRUE(ok);
  camera::Settings wrong;
  wrong.width = 640;
  EXPECT_FALSE((*ok)->configure(wrong));
  camera::Settings right;
  EXPECT_TRUE((*ok)->configure(right));
  FramePool tiny("tiny", 2, 100);
  ASSERT_TRUE((*ok)->start());
  auto f = (*ok)->dequeue(tiny, 5'000'000);
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().what().find("larger than pool"), std::string::npos);
}

}  // namespace
}  // namespace rangesift::record
