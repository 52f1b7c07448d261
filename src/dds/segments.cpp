#include "dds/segments.hpp"

#include <dds/dds.h>

#include <array>

#include "Segment.h"  // idlc output (build tree)
#include "dds/internal.hpp"
#include "dds/qos.hpp"
#include "dds/waiting_reader.hpp"

namespace rangesift::dds {
namespace {

using Sample = rangesift_msgs_msg_dds__Segment_;

Result<dds_entity_t> make_topic(const Participant& p, const std::string& topic) {
  const dds_entity_t t =
      dds_create_topic(p.handle(), &rangesift_msgs_msg_dds__Segment__desc, topic.c_str(), nullptr, nullptr);
  if (t < 0) return fail(Errc::invalid_argument, "dds: topic \"" + topic + "\": " + dds_strretcode(t));
  return t;
}

}  // namespace

struct SegmentWriter::Impl {
  std::shared_ptr<Participant> participant;
  dds_entity_t writer = 0;
  ~Impl() {
    if (writer > 0) dds_delete(writer);
  }
};

Result<SegmentWriter> SegmentWriter::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto t = make_topic(*participant, topic);
  if (!t) return std::unexpected(t.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(participant);
  const Qos qos = segments_qos(kSegmentHistory);
  impl->writer = dds_create_writer(impl->participant->handle(), *t, qos.get(), nullptr);
  if (impl->writer < 0) {
    const dds_return_t rc = impl->writer;
    impl->writer = 0;
    return fail(Errc::io, "dds: writer on \"" + topic + "\": " + dds_strretcode(rc));
  }
  return SegmentWriter(std::move(impl));
}

SegmentWriter::SegmentWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SegmentWriter::SegmentWriter(SegmentWriter&&) noexcept = default;
SegmentWriter& SegmentWriter::operator=(SegmentWriter&&) noexcept = default;
SegmentWriter::~SegmentWriter() = default;

Status SegmentWriter::publish(const SegmentSample& in) {
  if (in.pixels.size() != static_cast<std::size_t>(in.width) * in.height) {
    return fail(Errc::invalid_argument, "dds: segment " + std::to_string(in.sid) + ": " +
                                            std::to_string(in.pixels.size()) + " pixels for " +
                                            std::to_string(in.width) + "x" + std::to_string(in.height));
  }
  Sample s{};
  copy_segment_fields(in, s);
  s.width = in.width;
  s.height = in.height;
  // Borrowed for the write only (_release false: Cyclone does not free it).
  s.pixels._buffer = const_cast<std::uint8_t*>(in.pixels.data());
  s.pixels._length = s.pixels._maximum = static_cast<std::uint32_t>(in.pixels.size());
  s.pixels._release = false;
  if (const dds_return_t rc = dds_write(impl_->writer, &s); rc < 0) {
    return fail(Errc::io, std::string("dds: segment write: ") + dds_strretcode(rc));
  }
  return {};
}

std::size_t SegmentWriter::matched_readers() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(impl_->writer, &st) < 0) return 0;
  return st.current_count;
}

struct SegmentReader::Impl {
  std::shared_ptr<Participant> participant;  // outlives the reader
  WaitingReader reader;
  std::uint64_t bad = 0;
};

Result<SegmentReader> SegmentReader::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto t = make_topic(*participant, topic);
  if (!t) return std::unexpected(t.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(participant);
  const Qos qos = segments_qos(kSegmentHistory);
  if (auto st = impl->reader.open(impl->participant->handle(), *t, qos.get(), topic); !st)
    return std::unexpected(st.error());
  return SegmentReader(std::move(impl));
}

SegmentReader::SegmentReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SegmentReader::SegmentReader(SegmentReader&&) noexcept = default;
SegmentReader& SegmentReader::operator=(SegmentReader&&) noexcept = default;
SegmentReader::~SegmentReader() = default;

Status SegmentReader::take(std::vector<SegmentSample>& out, Nanos timeout_ns) {
  out.clear();
  return impl_->reader.take<8>(timeout_ns, [&](const void* sample) {
    const Sample& s = *static_cast<const Sample*>(sample);
    if (s.pixels._length != static_cast<std::uint64_t>(s.width) * s.height || s.width == 0 || s.height == 0) {
      ++impl_->bad;
      return;
    }
    SegmentSample o;
    copy_segment_fields(s, o);
    o.width = s.width;
    o.height = s.height;
    o.pixels.assign(s.pixels._buffer, s.pixels._buffer + s.pixels._length);
    out.push_back(std::move(o));
  });
}

std::uint64_t SegmentReader::bad() const noexcept { return impl_->bad; }

std::size_t SegmentReader::matched_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(impl_->reader.reader(), &st) < 0) return 0;
  return st.current_count;
}

}  // namespace rangesift::dds
