// `rangesift worker` as a separate process in a private network namespace (only lo up): a segment published on
// "rt/rangesift/segments" comes back on "rt/rangesift/worker_results" with exactly the result our own SIFT and
// search give locally; the worker's liveliness is seen, and a killed worker is seen as gone.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <regex>

#include "config/config.hpp"
#include "daemon/scene.hpp"
#include "daemon/stage_options.hpp"
#include "daemon_harness.hpp"
#include "db/database.hpp"
#include "dds/detections.hpp"
#include "dds/segments.hpp"
#include "netns.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"
#include "support/eventually.hpp"

namespace rangesift::test {
namespace {

// The worker's environment: a domain of the test's own, on lo only.
std::map<std::string, std::string> worker_env(int domain) {
  return {{"RANGESIFT__DDS__DOMAIN_ID", std::to_string(domain)}, {"RANGESIFT__DDS__INTERFACES", "[\"lo\"]"}};
}

// The configuration at `path` with the worker's environment, and the database it names: what the worker loads.
struct Loaded {
  config::Config config;
  db::Database database;
};
Result<Loaded> load_with(const std::string& path, const std::map<std::string, std::string>& env) {
  std::vector<std::string> env_text;
  for (const auto& [k, v] : env) env_text.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  auto cfg = config::load_file(path, envp.data());
  if (!cfg) return std::unexpected(cfg.error());
  auto database = db::Database::open(cfg->search.database);
  if (!database) return std::unexpected(database.error());
  return Loaded{std::move(*cfg), std::move(*database)};
}

// A segment's image: the graf poster as the demo camera sees it at about 2.4 m, grey.
cv::Mat graf_segment_image() {
  const std::string photo = std::filesystem::path(kDemoConfig).parent_path().string() + "/demo/graf.ppm";
  auto bgr = daemon::read_ppm(photo);
  if (!bgr) return {};
  cv::Mat grey, small;
  cv::cvtColor(*bgr, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, cv::Size(140, 140 * grey.rows / grey.cols), 0, 0, cv::INTER_AREA);
  return small;
}

// A segment sample of `image` (grey); the other fields are the test's.
dds::SegmentSample segment_of(const cv::Mat& image) {
  dds::SegmentSample seg;
  seg.width = static_cast<std::uint32_t>(image.cols);
  seg.height = static_cast<std::uint32_t>(image.rows);
  seg.pixels.assign(image.datastart, image.dataend);
  return seg;
}

// Publishes `seg` (best-effort: again until answered) and returns the worker's answer for its sid.
std::optional<dds::Detection> ask(dds::SegmentWriter& to_worker, dds::DetectionReader& from_worker,
                                  const dds::SegmentSample& seg) {
  std::vector<dds::Detection> batch;
  for (int i = 0; i < 40; ++i) {
    if (!to_worker.publish(seg)) return std::nullopt;
    if (!from_worker.take(batch, 250'000'000)) return std::nullopt;
    for (auto& b : batch) {
      if (b.result.sid == seg.sid) return b;
    }
  }
  return std::nullopt;
}

TEST(DdsWorker, AnswersASegmentAsLocalProcessingWouldAndIsSeenToDie) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  const std::string dir = temp_dir("dds-worker");
  const auto env = worker_env(23);
  auto loaded = load_with(kDemoConfig, env);
  ASSERT_TRUE(loaded) << loaded.error().message();
  const config::Config& cfg = loaded->config;
  const db::Database& database = loaded->database;

  const cv::Mat small = graf_segment_image();
  ASSERT_FALSE(small.empty());
  dds::SegmentSample seg = segment_of(small);
  seg.sid = 42;
  seg.frame_id = 7;
  seg.box_x = 10;
  seg.box_y = 20;
  seg.box_w = small.cols;
  seg.box_h = small.rows;
  seg.range_mm = 2400;
  seg.t_capture_ns = 123456789;

  // The same work locally, with the same configuration.
  const config::RuntimeParams params = config::runtime_params(cfg);
  sift::Sifter sifter(daemon::make_sift_options(cfg, params));
  search::Searcher searcher(database, daemon::make_search_options(cfg, params));
  sift::Features features;
  ASSERT_TRUE(sifter.process(small, features));
  auto local = searcher.process(features);
  ASSERT_TRUE(local) << local.error().message();
  ASSERT_EQ(database.object_name(local->object_id), "graf") << "the reference itself must recognise the poster";

  auto participant = dds::Participant::open(cfg.dds);
  ASSERT_TRUE(participant) << participant.error().message();
  auto to_worker = dds::SegmentWriter::open(*participant, std::string(dds::kSegmentsTopic));
  ASSERT_TRUE(to_worker) << to_worker.error().message();
  auto from_worker = dds::DetectionReader::open(*participant, std::string(dds::kWorkerResultsTopic));
  ASSERT_TRUE(from_worker) << from_worker.error().message();
  EXPECT_EQ(from_worker->live_writers(), 0u);

  Subprocess worker({kCli, "worker", "--config", kDemoConfig, "--seconds", "60"}, env, dir + "/w.out", dir + "/w.err");
  ASSERT_TRUE(eventually([&] { return to_worker->matched_readers() == 1 && from_worker->live_writers() == 1; }, 15000))
      << read_file(dir + "/w.err");

  const auto answer = ask(*to_worker, *from_worker, seg);
  ASSERT_TRUE(answer) << read_file(dir + "/w.err");
  const net::ResultDatagram& r = answer->result;
  EXPECT_EQ(r.object_id, local->object_id);
  EXPECT_EQ(r.votes, local->votes);
  EXPECT_EQ(r.runner_up_id, local->runner_up_id);
  EXPECT_EQ(r.runner_up_votes, local->runner_up_votes);
  EXPECT_EQ(r.descriptors, features.size());
  EXPECT_EQ(answer->object_name, "graf");
  EXPECT_NE(r.flags & net::kRecognised, 0u);
  EXPECT_EQ(r.frame_id, seg.frame_id);
  EXPECT_EQ(r.box_x, seg.box_x);
  EXPECT_EQ(r.box_w, seg.box_w);
  EXPECT_EQ(r.range_mm, seg.range_mm);
  EXPECT_EQ(r.t_capture_ns, seg.t_capture_ns);

  // A killed worker (no goodbye) is seen as not alive once its liveliness lease runs out.
  worker.signal(SIGKILL);
  EXPECT_EQ(worker.wait(2000), -2);
  EXPECT_TRUE(eventually([&] { return from_worker->live_writers() == 0; }, 5000)) << "lease 1 s";
}

// SIGHUP to a worker, as to the daemon: the file's runtime parameters apply from the next segment (here the search
// cutoff, so the votes change to what local search with the new cutoff gives); a rejected file changes nothing and
// the log names the bad key; a key a worker cannot change at run time is named as needing a restart.
TEST(DdsWorker, SighupAppliesTheFilesRuntimeParametersAndARejectedFileChangesNothing) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  const std::string dir = temp_dir("dds-worker-hup");
  const std::string file = dir + "/worker.toml";
  const std::string text = demo_text();
  ASSERT_NE(text.find("cutoff = 100"), std::string::npos);
  auto write = [&](const std::string& t) { std::ofstream(file, std::ios::trunc) << t; };
  write(text);
  const auto env = worker_env(25);
  auto loaded = load_with(file, env);
  ASSERT_TRUE(loaded) << loaded.error().message();
  const config::Config& cfg = loaded->config;
  const db::Database& database = loaded->database;
  const cv::Mat small = graf_segment_image();
  ASSERT_FALSE(small.empty());
  dds::SegmentSample seg = segment_of(small);

  // Local references at the file's cutoff and at the new one.
  config::RuntimeParams params = config::runtime_params(cfg);
  sift::Sifter sifter(daemon::make_sift_options(cfg, params));
  sift::Features features;
  ASSERT_TRUE(sifter.process(small, features));
  search::Searcher searcher(database, daemon::make_search_options(cfg, params));
  auto before = searcher.process(features);
  params.cutoff = 40;
  ASSERT_TRUE(searcher.set_options(daemon::make_search_options(cfg, params)));
  auto after = searcher.process(features);
  ASSERT_TRUE(before && after);
  ASSERT_NE(before->votes, after->votes) << "the new cutoff must make a difference for this test to show anything";

  auto participant = dds::Participant::open(cfg.dds);
  ASSERT_TRUE(participant) << participant.error().message();
  auto to_worker = dds::SegmentWriter::open(*participant, std::string(dds::kSegmentsTopic));
  auto from_worker = dds::DetectionReader::open(*participant, std::string(dds::kWorkerResultsTopic));
  ASSERT_TRUE(to_worker && from_worker);
  Subprocess worker({kCli, "worker", "--config", file, "--seconds", "60"}, env, dir + "/w.out", dir + "/w.err");
  ASSERT_TRUE(eventually([&] { return to_worker->matched_readers() == 1 && from_worker->live_writers() == 1; }, 15000))
      << read_file(dir + "/w.err");
  seg.sid = 1;
  auto a = ask(*to_worker, *from_worker, seg);
  ASSERT_TRUE(a) << read_file(dir + "/w.err");
  EXPECT_EQ(a->result.votes, before->votes);

  // The new cutoff, and a key a worker cannot change at run time.
  std::string changed = std::regex_replace(text, std::regex("cutoff = 100"), "cutoff = 40");
  changed = std::regex_replace(changed, std::regex("status_period_ms = 1000"), "status_period_ms = 2000");
  write(changed);
  worker.signal(SIGHUP);
  ASSERT_TRUE(eventually([&] { return read_file(dir + "/w.err").find("reload 1: ") != std::string::npos; }, 5000))
      << read_file(dir + "/w.err");
  std::string log = read_file(dir + "/w.err");
  EXPECT_NE(log.find("reload 1: applied search.cutoff; needs a restart (not applied): daemon.status_period_ms"),
            std::string::npos)
      << log;
  seg.sid = 2;
  a = ask(*to_worker, *from_worker, seg);
  ASSERT_TRUE(a) << read_file(dir + "/w.err");
  EXPECT_EQ(a->result.votes, after->votes);
  EXPECT_EQ(a->result.object_id, after->object_id);

  // A bad value: rejected, named, and the running parameters stay in force.
  write(std::regex_replace(text, std::regex("cutoff = 100"), "cutoff = 0"));
  worker.signal(SIGHUP);
  ASSERT_TRUE(eventually(
      [&] { return read_file(dir + "/w.err").find("reload 2: new configuration rejected") != std::string::npos; },
      5000))
      << read_file(dir + "/w.err");
  log = read_file(dir + "/w.err");
  EXPECT_NE(log.find("cutoff", log.find("reload 2:")), std::string::npos) << log;
  seg.sid = 3;
  a = ask(*to_worker, *from_worker, seg);
  ASSERT_TRUE(a) << log;
  EXPECT_EQ(a->result.votes, after->votes);
  EXPECT_EQ(worker.wait(0), -1) << "the worker must still run: " << log;
}

TEST(DdsWorker, SegmentWriterRefusesPixelsThatDoNotFitTheSize) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  config::DdsSection s;
  s.domain_id = 24;
  s.interfaces = {"lo"};
  auto p = dds::Participant::open(s);
  ASSERT_TRUE(p) << p.error().message();
  auto w = dds::SegmentWriter::open(*p, std::string(dds::kSegmentsTopic));
  ASSERT_TRUE(w) << w.error().message();
  dds::SegmentSample seg;
  seg.sid = 5;
  seg.width = 10;
  seg.height = 10;
  seg.pixels.resize(99);
  auto st = w->publish(seg);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message().find("99 pixels for 10x10"), std::string::npos) << st.error().message();
}

}  // namespace
}  // namespace rangesift::test
