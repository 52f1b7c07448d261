// The DDS output's pieces in one process: the Cyclone configuration built from [dds], the [dds] section's
// validation, the IDL and the ROS 2 .msg staying field-for-field identical, and a writer -> reader round trip on
// loopback inside a private network namespace (nothing leaves the machine).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#if defined(RANGESIFT_RAW_DDS)
#include <dds/dds.h>

#include "Descriptors.h"  // idlc output (build tree)
#endif
#include "dds/descriptors.hpp"
#include "dds/detections.hpp"
#include "dds/participant.hpp"
#include "netns.hpp"

namespace rangesift {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The smallest configuration the loader accepts, plus `extra`.
const std::string kBase = R"(
[[camera]]
name = "colour"
role = "colour"
driver = "synthetic"
[[camera]]
name = "range"
role = "range"
driver = "synthetic"
[[scene.object]]
name = "a"
image = "a.ppm"
[search]
database = "x.rsdb"
)";

Result<config::Config> load(const std::string& extra) {
  return config::load_text(kBase + extra, "t.toml", "/tmp", nullptr);
}

TEST(CycloneXml, InterfacesByNameOrAddressAndTheRawOverride) {
  config::DdsSection s;
  EXPECT_EQ(dds::cyclone_xml(s), "");  // Cyclone's own defaults (and CYCLONEDDS_URI)
  s.interfaces = {"lo", "192.168.7.2", "we\"ird<"};
  EXPECT_EQ(dds::cyclone_xml(s),
            "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
            "<NetworkInterface address=\"192.168.7.2\"/><NetworkInterface name=\"we&quot;ird&lt;\"/>"
            "</Interfaces></General></Domain></CycloneDDS>");
  s.xml = "<CycloneDDS/>";
  EXPECT_EQ(dds::cyclone_xml(s), "<CycloneDDS/>");
}

TEST(DdsConfig, SectionIsReadAndBadValuesAreNamed) {
  auto c = load("[dds]\nenabled = true\ndomain_id = 7\ninterfaces = [\"lo\"]\n");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_TRUE(c->dds.enabled);
  EXPECT_EQ(c->dds.domain_id, 7);
  EXPECT_EQ(c->dds.interfaces, std::vector<std::string>{"lo"});
  EXPECT_EQ(c->dds.topic, "rt/rangesift/detections");

  auto d = load("");
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->dds.enabled);  // off unless asked for

  auto bad = load("[dds]\ndomain_id = 300\ninterfaces = \"lo\"\ntopic = \"rt/a b\"\ncolour = 1\n");
  ASSERT_FALSE(bad);
  const std::string m = bad.error().message();
  EXPECT_NE(m.find("dds.domain_id: 300: out of range"), std::string::npos) << m;
  EXPECT_NE(m.find("dds.interfaces: \"lo\": expected an array of strings"), std::string::npos) << m;
  EXPECT_NE(m.find("dds.topic: \"rt/a b\""), std::string::npos) << m;
  EXPECT_NE(m.find("colour"), std::string::npos) << m;  // unknown key named
  EXPECT_NE(m.find("t.toml:"), std::string::npos) << m;
}

TEST(OffloadConfig, LocalUnlessAskedAndBadValuesAreNamed) {
  auto d = load("");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->offload.mode, config::OffloadMode::local);
  EXPECT_EQ(d->offload.deadline_ms, 500);
  EXPECT_EQ(d->offload.max_in_flight, 2);

  auto c = load("[offload]\nmode = \"remote\"\ndeadline_ms = 250\nmax_in_flight = 3\n");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->offload.mode, config::OffloadMode::remote);
  EXPECT_EQ(c->offload.deadline_ms, 250);
  EXPECT_EQ(c->offload.max_in_flight, 3);

  auto rs = load("[offload]\nmode = \"remote-search\"\n");
  ASSERT_TRUE(rs) << rs.error().message();
  EXPECT_EQ(rs->offload.mode, config::OffloadMode::remote_search);

  auto bad = load("[offload]\nmode = \"cluster\"\ndeadline_ms = 5\nmax_in_flight = 0\nworkers = 2\n");
  ASSERT_FALSE(bad);
  const std::string m = bad.error().message();
  EXPECT_NE(m.find("offload.mode"), std::string::npos) << m;
  EXPECT_NE(m.find("cluster"), std::string::npos) << m;
  EXPECT_NE(m.find("expected one of local, remote, remote-search"), std::string::npos) << m;
  EXPECT_NE(m.find("offload.deadline_ms: 5: out of range"), std::string::npos) << m;
  EXPECT_NE(m.find("offload.max_in_flight: 0: out of range"), std::string::npos) << m;
  EXPECT_NE(m.find("workers"), std::string::npos) << m;  // unknown key named
}

// (name, IDL type) of each field, in order; the .msg's ROS types mapped to IDL's.
std::vector<std::pair<std::string, std::string>> idl_fields() {
  const std::string text = read(RANGESIFT_SOURCE_DIR "/src/dds/idl/Detection.idl");
  const auto open = text.find("struct Detection_ {");
  const auto close = text.find("};", open);
  std::vector<std::pair<std::string, std::string>> out;
  const std::regex field(R"(^\s*([a-z ]+?)\s+([a-z_]+);)");
  std::stringstream lines(text.substr(open, close - open));
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, field)) out.emplace_back(m[2], m[1]);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> msg_fields() {
  const std::map<std::string, std::string> to_idl{{"uint64", "unsigned long long"},
                                                  {"int64", "long long"},
                                                  {"uint32", "unsigned long"},
                                                  {"int32", "long"},
                                                  {"float32", "float"},
                                                  {"float64", "double"},
                                                  {"string", "string"}};
  std::vector<std::pair<std::string, std::string>> out;
  std::stringstream lines(read(RANGESIFT_SOURCE_DIR "/src/dds/idl/Detection.msg"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream w(line);
    std::string type, name;
    w >> type >> name;
    auto it = to_idl.find(type);
    out.emplace_back(name, it == to_idl.end() ? "?" + type : it->second);
  }
  return out;
}

TEST(DetectionType, IdlAndRos2MessageAgreeFieldForField) {
  const auto idl = idl_fields();
  ASSERT_EQ(idl.size(), 18u);  // every field of the UDP datagram, plus the object name
  EXPECT_EQ(idl, msg_fields());
}

// Once per process, before any DDS thread exists.
bool private_network() {
  static const bool ok = testing::enter_private_netns();
  return ok;
}

config::DdsSection loopback(int domain) {
  config::DdsSection s;
  s.enabled = true;
  s.domain_id = domain;
  s.interfaces = {"lo"};
  return s;
}

TEST(DetectionTopic, RosNamedTypeRoundTripsEveryFieldReliably) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!private_network()) GTEST_SKIP() << "no private network namespace";
  auto p = dds::Participant::open(loopback(11));
  ASSERT_TRUE(p) << p.error().message();
  auto w = dds::DetectionWriter::open(*p, "rt/rangesift/detections");
  ASSERT_TRUE(w) << w.error().message();
  auto r = dds::DetectionReader::open(*p, "rt/rangesift/detections");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(w->type_name(), dds::kDetectionTypeName);
  EXPECT_EQ(w->topic_name(), "rt/rangesift/detections");
  for (int i = 0; i < 200 && (w->matched_readers() == 0 || r->matched_writers() == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(w->matched_readers(), 1u);

  std::vector<dds::Detection> sent;
  for (std::uint64_t i = 0; i < 100; ++i) {
    net::ResultDatagram d{};
    d.sequence = i;
    d.sid = 1000 + i;
    d.frame_id = 7 * i;
    d.object_id = i % 3 == 0 ? -1 : static_cast<std::int32_t>(i % 5);
    d.runner_up_id = 2;
    d.votes = static_cast<std::uint32_t>(i);
    d.runner_up_votes = 1;
    d.descriptors = 500;
    d.box_x = -3;
    d.box_y = 4;
    d.box_w = 50;
    d.box_h = 60;
    d.range_mm = 2500.5F;
    d.scale = 0.75F;
    d.t_capture_ns = 123456789012345;
    d.t_publish_ns = 123456789012345 + static_cast<Nanos>(i);
    d.flags = net::kRecognised | net::kRescaled;
    const std::string name = d.object_id < 0 ? "" : "object-" + std::to_string(d.object_id);
    ASSERT_TRUE(w->publish(d, name));
    sent.push_back({d, name});
  }
  std::vector<dds::Detection> got, batch;
  for (int i = 0; i < 100 && got.size() < sent.size(); ++i) {
    ASSERT_TRUE(r->take(batch, 50'000'000));
    got.insert(got.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(got, sent);  // all of them, in order, every field
}

TEST(DescriptorTopic, SizesAreCheckedBothWaysAndASampleRoundTripsEveryField) {
  EXPECT_EQ(dds::descriptor_sample_problem(2, 256, 4), "");
  EXPECT_EQ(dds::descriptor_sample_problem(2, 255, 4), "255 descriptor bytes for 2 descriptors");
  EXPECT_EQ(dds::descriptor_sample_problem(2, 256, 3), "3 position floats for 2 keypoints");
  EXPECT_NE(dds::descriptor_sample_problem(dds::kMaxDescriptorCount + 1, 0, 0).find("more than 65536"),
            std::string::npos);
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!private_network()) GTEST_SKIP() << "no private network namespace";
  auto p = dds::Participant::open(loopback(13));
  ASSERT_TRUE(p) << p.error().message();
  auto w = dds::DescriptorWriter::open(*p, std::string(dds::kDescriptorsTopic));
  ASSERT_TRUE(w) << w.error().message();
  auto r = dds::DescriptorReader::open(*p, std::string(dds::kDescriptorsTopic));
  ASSERT_TRUE(r) << r.error().message();
  for (int i = 0; i < 200 && (w->matched_readers() == 0 || r->matched_writers() == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(w->matched_readers(), 1u);

  dds::DescriptorSample s;
  s.sid = 77;
  s.frame_id = 9;
  s.box_x = -1;
  s.box_y = 2;
  s.box_w = 30;
  s.box_h = 40;
  s.range_mm = 1234.5F;
  s.scale = 0.5F;
  s.t_capture_ns = 987654321;
  s.flags = net::kRescaled;
  s.count = 500;  // the issue's typical segment: 64 000 descriptor bytes
  for (std::size_t i = 0; i < 500 * dds::kDescriptorBytes; ++i)
    s.descriptors.push_back(static_cast<std::uint8_t>(i * 7));
  for (std::size_t i = 0; i < 1000; ++i) s.xy.push_back(static_cast<float>(i) * 0.25F);
  s.worker = 0x1234;
  dds::DescriptorSample bad = s;
  bad.descriptors.pop_back();
  auto refused = w->publish(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message().find("63999 descriptor bytes for 500 descriptors"), std::string::npos)
      << refused.error().message();

  ASSERT_TRUE(w->publish(s));
  std::vector<dds::DescriptorSample> got;
  for (int i = 0; i < 100 && got.empty(); ++i) ASSERT_TRUE(r->take(got, 50'000'000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], s);
  EXPECT_EQ(r->bad(), 0u);
}

#if defined(RANGESIFT_RAW_DDS)
// A sample whose sequences do not fit its count, written with Cyclone's C API (our writer refuses to): the reader
// drops it before copying anything, counts it and keeps the reason; a good sample after it still arrives.
TEST(DescriptorTopic, ReaderDropsASampleWhoseSizesDoNotFitItsCount) {
  if (!private_network()) GTEST_SKIP() << "no private network namespace";
  auto p = dds::Participant::open(loopback(14));
  ASSERT_TRUE(p) << p.error().message();
  auto r = dds::DescriptorReader::open(*p, std::string(dds::kDescriptorsTopic));
  ASSERT_TRUE(r) << r.error().message();
  auto good_writer = dds::DescriptorWriter::open(*p, std::string(dds::kDescriptorsTopic));
  ASSERT_TRUE(good_writer) << good_writer.error().message();
  const dds_entity_t topic = dds_find_topic(DDS_FIND_SCOPE_PARTICIPANT, (*p)->handle(),
                                            std::string(dds::kDescriptorsTopic).c_str(), nullptr, DDS_SECS(1));
  ASSERT_GT(topic, 0) << dds_strretcode(topic);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  const dds_entity_t raw = dds_create_writer((*p)->handle(), topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(raw, 0) << dds_strretcode(raw);
  dds_publication_matched_status_t st{};
  for (int i = 0; i < 200 && (st.current_count == 0 || r->matched_writers() < 2); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    (void)dds_get_publication_matched_status(raw, &st);
  }
  ASSERT_EQ(st.current_count, 1u);

  std::vector<std::uint8_t> bytes(10, 1);
  std::vector<float> xy(1000, 0.5F);
  rangesift_msgs_msg_dds__Descriptors_ bad{};
  bad.sid = 5;
  bad.count = 500;
  bad.descriptors._buffer = bytes.data();
  bad.descriptors._length = bad.descriptors._maximum = static_cast<std::uint32_t>(bytes.size());
  bad.descriptors._release = false;
  bad.xy._buffer = xy.data();
  bad.xy._length = bad.xy._maximum = static_cast<std::uint32_t>(xy.size());
  bad.xy._release = false;
  ASSERT_EQ(dds_write(raw, &bad), DDS_RETCODE_OK);
  dds::DescriptorSample good;
  good.sid = 6;
  ASSERT_TRUE(good_writer->publish(good));  // count 0, empty sequences: consistent

  std::vector<dds::DescriptorSample> got, batch;
  for (int i = 0; i < 100 && (got.empty() || r->bad() == 0); ++i) {
    ASSERT_TRUE(r->take(batch, 20'000'000));
    got.insert(got.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(r->bad(), 1u);
  EXPECT_EQ(r->last_problem(), "segment 5: 10 descriptor bytes for 500 descriptors");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sid, 6u);
  dds_delete(raw);
}
#endif

// A worker's results writer has manual liveliness: it is live while its owner's loop asserts it, and lapses when the
// loop stops (hung) although the process and Cyclone's threads run on; an automatic writer in the same process
// stays live meanwhile. The reader side sees both through live_writers(), as the daemon's WorkerLink does.
TEST(DetectionTopic, ManualLivelinessLapsesWhenItsOwnerStopsAssertingAndReturnsWhenItResumes) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!private_network()) GTEST_SKIP() << "no private network namespace";
  auto p = dds::Participant::open(loopback(15));
  ASSERT_TRUE(p) << p.error().message();
  constexpr Nanos kLease = 300'000'000;
  auto manual = dds::DetectionWriter::open(*p, "rt/test/manual", kLease, dds::Liveliness::manual);
  auto automatic = dds::DetectionWriter::open(*p, "rt/test/automatic", kLease, dds::Liveliness::automatic);
  ASSERT_TRUE(manual && automatic);
  auto manual_r = dds::DetectionReader::open(*p, "rt/test/manual");
  auto automatic_r = dds::DetectionReader::open(*p, "rt/test/automatic");
  ASSERT_TRUE(manual_r && automatic_r);
  // Asserting every 50 ms for a second: live throughout (after the first assertion).
  bool manual_seen = false, manual_lapsed_while_asserted = false;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(manual->assert_alive());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (manual_r->live_writers() == 1)
      manual_seen = true;
    else if (manual_seen)
      manual_lapsed_while_asserted = true;
  }
  EXPECT_TRUE(manual_seen);
  EXPECT_FALSE(manual_lapsed_while_asserted);
  EXPECT_EQ(automatic_r->live_writers(), 1u);
  // The owner stops asserting: the manual writer lapses within a few leases; the automatic one does not.
  bool lapsed = false;
  for (int i = 0; i < 60 && !lapsed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    lapsed = manual_r->live_writers() == 0;
  }
  EXPECT_TRUE(lapsed) << "a manual writer whose owner stopped asserting stayed live";
  EXPECT_EQ(manual_r->matched_writers(), 1u);  // still matched: lapsed, not gone
  EXPECT_EQ(automatic_r->live_writers(), 1u);
  // It resumes: live again. (Within one process Cyclone 0.10 revives a lapsed writer on its next write, not on an
  // assertion; across processes, the worker's case, an assertion does: Offload.StalledWorkerIsDroppedAndUsedAgain...)
  bool back = false;
  for (int i = 0; i < 40 && !back; ++i) {
    ASSERT_TRUE(manual->publish(net::ResultDatagram{}, ""));
    ASSERT_TRUE(manual->assert_alive());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    back = manual_r->live_writers() == 1;
  }
  EXPECT_TRUE(back);
}

TEST(DetectionTopic, ParticipantRefusesABadConfigurationWithItsText) {
  if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
  if (!private_network()) GTEST_SKIP() << "no private network namespace";
  config::DdsSection s = loopback(12);
  s.interfaces = {"no-such-interface0"};
  auto p = dds::Participant::open(s);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message().find("no-such-interface0"), std::string::npos) << p.error().message();
}

}  // namespace
}  // namespace rangesift
