// rangesiftd on the demo configuration with [dds] enabled, inside a private network namespace with only lo up:
// a subscriber in this test receives, on the ROS 2-named topic, exactly the results the UDP datagrams carry,
// and `rangesift dds listen` prints them.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "daemon_harness.hpp"
#include "db/database.hpp"
#include "dds/detections.hpp"
#include "net/udp.hpp"
#include "netns.hpp"

namespace rangesift::test {
namespace {

TEST(DaemonDds, PublishesTheUdpResultsOnTheRos2NamedTopic) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  DaemonRun run("dds", 7);
  run.env["RANGESIFT__DDS__ENABLED"] = "true";
  run.env["RANGESIFT__DDS__DOMAIN_ID"] = "21";
  run.env["RANGESIFT__DDS__INTERFACES"] = "[\"lo\"]";
  // The configuration as the daemon will see it: UDP endpoint, [dds] section, database.
  std::vector<std::string> env_text;
  for (auto& [k, v] : run.env) env_text.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  auto cfg = config::load_file(kDemoConfig, envp.data());
  ASSERT_TRUE(cfg) << cfg.error().message();
  ASSERT_EQ(cfg->dds.domain_id, 21);
  auto database = db::Database::open(cfg->search.database);
  ASSERT_TRUE(database) << database.error().message();

  auto rx = net::Receiver::open(daemon::make_endpoint(*cfg));
  ASSERT_TRUE(rx) << rx.error().message();
  auto participant = dds::Participant::open(cfg->dds);
  ASSERT_TRUE(participant) << participant.error().message();
  auto reader = dds::DetectionReader::open(*participant, std::string(cfg->dds.topic));
  ASSERT_TRUE(reader) << reader.error().message();
  Subprocess listen({kCli, "dds", "listen", "--config", kDemoConfig, "--json", "--count", "5", "--seconds", "25"},
                    run.env, run.dir + "/l.out", run.dir + "/l.err");
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/d.out", run.dir + "/d.err");

  std::map<std::uint64_t, net::ResultDatagram> udp;
  std::vector<dds::Detection> dds_got, batch;
  std::array<std::uint8_t, 2048> buf{};
  const Nanos end = monotonic_ns() + 20'000'000'000;
  while (monotonic_ns() < end && (udp.size() < 60 || dds_got.size() < 60) && d.running()) {
    auto n = rx->receive(buf, 10);
    ASSERT_TRUE(n) << n.error().message();
    if (*n > 0) {
      auto dg = net::decode(std::span<const std::uint8_t>(buf.data(), *n));
      ASSERT_TRUE(dg) << dg.error().message();
      udp[dg->sequence] = *dg;
    }
    ASSERT_TRUE(reader->take(batch, 5'000'000));
    dds_got.insert(dds_got.end(), batch.begin(), batch.end());
  }
  // The daemon counts a sample once its write has returned, which can be just after the reader already has it.
  std::string json = status(run.socket);
  for (int i = 0; i < 100 && json_number(json, "dds_published") < static_cast<double>(dds_got.size()); ++i) {
    sleep_until_ns(monotonic_ns() + 20'000'000);
    json = status(run.socket);
  }
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(5000), 0) << run.dir << "\n" << read_file(run.dir + "/d.err");
  EXPECT_EQ(listen.wait(10000), 0) << read_file(run.dir + "/l.err");
  ASSERT_GE(dds_got.size(), 60u) << read_file(run.dir + "/d.err");

  // Same values as the datagram with the same sequence number, and the database's object name.
  std::size_t common = 0, named = 0;
  for (const auto& det : dds_got) {
    auto it = udp.find(det.result.sequence);
    if (it == udp.end()) continue;
    ++common;
    EXPECT_EQ(det.result, it->second) << "seq " << det.result.sequence;
    const std::string want = det.result.object_id >= 0 ? std::string(database->object_name(det.result.object_id)) : "";
    EXPECT_EQ(det.object_name, want) << "seq " << det.result.sequence;
    named += det.object_name.empty() ? 0 : 1;
  }
  EXPECT_GE(common, 50u);
  EXPECT_GT(named, 0u) << "the demo recognises its posters";
  // Reliable: once matched, no result is missing (sequence numbers contiguous, in order).
  for (std::size_t i = 1; i < dds_got.size(); ++i) {
    ASSERT_EQ(dds_got[i].result.sequence, dds_got[i - 1].result.sequence + 1) << "at " << i;
  }
  EXPECT_GE(json_number(json, "dds_published"), 60) << json;
  EXPECT_EQ(json_number(json, "dds_failures"), 0) << json;

  // `rangesift dds listen` printed five detections as JSON lines.
  const std::string out = read_file(run.dir + "/l.out");
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 5) << out;
  EXPECT_EQ(out.rfind("{\"seq\":", 0), 0u) << out;
}

TEST(DaemonDds, EnabledWithAnUnknownInterfaceFailsStartUpNamingIt) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
  DaemonRun run("dds-bad", 8);
  run.env["RANGESIFT__DDS__ENABLED"] = "true";
  run.env["RANGESIFT__DDS__INTERFACES"] = "[\"nosuch9\"]";
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/d.out", run.dir + "/d.err");
  const int rc = d.wait(15000);
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, -1) << "still running";
  EXPECT_NE(read_file(run.dir + "/d.err").find("nosuch9"), std::string::npos) << read_file(run.dir + "/d.err");
}

}  // namespace
}  // namespace rangesift::test
