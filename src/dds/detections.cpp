#include "dds/detections.hpp"

#include <dds/dds.h>

#include <array>

#include "Detection.h"  // idlc output (build tree)
#include "dds/endpoints.hpp"
#include "dds/internal.hpp"
#include "dds/qos.hpp"

namespace rangesift::dds {
namespace {

using Sample = rangesift_msgs_msg_dds__Detection_;

void to_sample(const net::ResultDatagram& d, const std::string& name, Sample& s) noexcept {
  s.result_seq = d.sequence;
  s.sid = d.sid;
  s.frame_id = d.frame_id;
  s.object_id = d.object_id;
  s.object_name = const_cast<char*>(name.c_str());  // only read by dds_write
  s.runner_up_id = d.runner_up_id;
  s.votes = d.votes;
  s.runner_up_votes = d.runner_up_votes;
  s.descriptors = d.descriptors;
  s.box_x = d.box_x;
  s.box_y = d.box_y;
  s.box_w = d.box_w;
  s.box_h = d.box_h;
  s.range_mm = d.range_mm;
  s.scale = d.scale;
  s.t_capture_ns = d.t_capture_ns;
  s.t_publish_ns = d.t_publish_ns;
  s.flags = d.flags;
}

Detection from_sample(const Sample& s) {
  Detection out;
  datagram_from_detection(&s, out.result);
  if (s.object_name != nullptr) out.object_name = s.object_name;
  return out;
}

}  // namespace

std::uint64_t fold_guid(const dds_guid_t& g) noexcept {
  std::uint64_t h = 14695981039346656037ull;
  for (const std::uint8_t b : g.v) h = (h ^ b) * 1099511628211ull;
  return h == 0 ? 1 : h;
}

void datagram_from_detection(const void* sample, net::ResultDatagram& d) noexcept {
  const Sample& s = *static_cast<const Sample*>(sample);
  d.sequence = s.result_seq;
  d.sid = s.sid;
  d.frame_id = s.frame_id;
  d.object_id = s.object_id;
  d.runner_up_id = s.runner_up_id;
  d.votes = s.votes;
  d.runner_up_votes = s.runner_up_votes;
  d.descriptors = s.descriptors;
  d.box_x = s.box_x;
  d.box_y = s.box_y;
  d.box_w = s.box_w;
  d.box_h = s.box_h;
  d.range_mm = s.range_mm;
  d.scale = s.scale;
  d.t_capture_ns = s.t_capture_ns;
  d.t_publish_ns = s.t_publish_ns;
  d.flags = s.flags;
}

// ---- writer ----

struct DetectionWriter::Impl {
  WriterEndpoint endpoint;
  std::string name;  // NUL-terminated copy of the object name; capacity reserved once
};

Result<DetectionWriter> DetectionWriter::open(std::shared_ptr<Participant> participant, const std::string& topic,
                                              Nanos liveliness_lease_ns, Liveliness kind) {
  auto impl = std::make_unique<Impl>();
  impl->name.reserve(256);
  const Qos qos = results_qos(kDetectionHistory);
  if (liveliness_lease_ns > 0) {
    dds_qset_liveliness(qos.get(),
                        kind == Liveliness::manual ? DDS_LIVELINESS_MANUAL_BY_TOPIC : DDS_LIVELINESS_AUTOMATIC,
                        liveliness_lease_ns);
  }
  if (auto st = impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Detection__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
  return DetectionWriter(std::move(impl));
}

DetectionWriter::DetectionWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DetectionWriter::DetectionWriter(DetectionWriter&&) noexcept = default;
DetectionWriter& DetectionWriter::operator=(DetectionWriter&&) noexcept = default;
DetectionWriter::~DetectionWriter() = default;

Status DetectionWriter::publish(const net::ResultDatagram& d, std::string_view object_name) {
  impl_->name.assign(object_name);
  Sample s{};
  to_sample(d, impl_->name, s);
  if (const dds_return_t rc = dds_write(impl_->endpoint.writer(), &s); rc < 0) {
    return fail(rc == DDS_RETCODE_TIMEOUT ? Errc::timeout : Errc::io, std::string("dds: write: ") + dds_strretcode(rc));
  }
  return {};
}

Status DetectionWriter::assert_alive() {
  if (const dds_return_t rc = dds_assert_liveliness(impl_->endpoint.writer()); rc < 0)
    return fail(Errc::io, std::string("dds: assert liveliness: ") + dds_strretcode(rc));
  return {};
}

std::size_t DetectionWriter::matched_readers() const { return impl_->endpoint.matched_readers(); }

std::string DetectionWriter::type_name() const {
  std::array<char, 256> buf{};
  if (dds_get_type_name(impl_->endpoint.topic(), buf.data(), buf.size()) < 0) return {};
  return buf.data();
}

std::uint64_t DetectionWriter::endpoint_id() const {
  dds_guid_t g{};
  if (dds_get_guid(impl_->endpoint.writer(), &g) < 0) return 0;
  return fold_guid(g);
}

std::string DetectionWriter::topic_name() const {
  std::array<char, 256> buf{};
  if (dds_get_name(impl_->endpoint.topic(), buf.data(), buf.size()) < 0) return {};
  return buf.data();
}

// ---- reader ----

struct DetectionReader::Impl {
  ReaderEndpoint endpoint;
};

Result<DetectionReader> DetectionReader::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto impl = std::make_unique<Impl>();
  const Qos qos = results_qos(kDetectionHistory);
  if (auto st = impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Detection__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
  return DetectionReader(std::move(impl));
}

DetectionReader::DetectionReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DetectionReader::DetectionReader(DetectionReader&&) noexcept = default;
DetectionReader& DetectionReader::operator=(DetectionReader&&) noexcept = default;
DetectionReader::~DetectionReader() = default;

Status DetectionReader::take(std::vector<Detection>& out, Nanos timeout_ns) {
  out.clear();
  return impl_->endpoint.reader().take<64>(
      timeout_ns, [&](const void* sample) { out.push_back(from_sample(*static_cast<const Sample*>(sample))); });
}

std::size_t DetectionReader::matched_writers() const { return impl_->endpoint.matched_writers(); }

std::size_t DetectionReader::live_writers() const {
  dds_liveliness_changed_status_t st{};
  if (dds_get_liveliness_changed_status(impl_->endpoint.reader().reader(), &st) < 0) return 0;
  return st.alive_count;
}

}  // namespace rangesift::dds
