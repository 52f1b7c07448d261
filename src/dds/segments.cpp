#include "dds/segments.hpp"

#include <dds/dds.h>

#include "Segment.h"  // idlc output (build tree)
#include "dds/endpoints.hpp"
#include "dds/internal.hpp"
#include "dds/qos.hpp"

namespace rangesift::dds {
namespace {

using Sample = rangesift_msgs_msg_dds__Segment_;

}  // namespace

struct SegmentWriter::Impl {
  WriterEndpoint endpoint;
};

Result<SegmentWriter> SegmentWriter::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto impl = std::make_unique<Impl>();
  const Qos qos = segments_qos(kSegmentHistory);
  if (auto st = impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Segment__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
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
  copy_sample_fields(in, s);
  s.width = in.width;
  s.height = in.height;
  // Borrowed for the write only (_release false: Cyclone does not free it).
  s.pixels._buffer = const_cast<std::uint8_t*>(in.pixels.data());
  s.pixels._length = s.pixels._maximum = static_cast<std::uint32_t>(in.pixels.size());
  s.pixels._release = false;
  if (const dds_return_t rc = dds_write(impl_->endpoint.writer(), &s); rc < 0) {
    return fail(Errc::io, std::string("dds: segment write: ") + dds_strretcode(rc));
  }
  return {};
}

std::size_t SegmentWriter::matched_readers() const { return impl_->endpoint.matched_readers(); }

struct SegmentReader::Impl {
  ReaderEndpoint endpoint;
  std::uint64_t bad = 0;
};

Result<SegmentReader> SegmentReader::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto impl = std::make_unique<Impl>();
  const Qos qos = segments_qos(kSegmentHistory);
  if (auto st = impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Segment__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
  return SegmentReader(std::move(impl));
}

SegmentReader::SegmentReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SegmentReader::SegmentReader(SegmentReader&&) noexcept = default;
SegmentReader& SegmentReader::operator=(SegmentReader&&) noexcept = default;
SegmentReader::~SegmentReader() = default;

Status SegmentReader::take(std::vector<SegmentSample>& out, Nanos timeout_ns) {
  out.clear();
  return impl_->endpoint.reader().take<8>(timeout_ns, [&](const void* sample) {
    const Sample& s = *static_cast<const Sample*>(sample);
    if (s.pixels._length != static_cast<std::uint64_t>(s.width) * s.height || s.width == 0 || s.height == 0) {
      ++impl_->bad;
      return;
    }
    SegmentSample o;
    copy_sample_fields(s, o);
    o.width = s.width;
    o.height = s.height;
    o.pixels.assign(s.pixels._buffer, s.pixels._buffer + s.pixels._length);
    out.push_back(std::move(o));
  });
}

std::uint64_t SegmentReader::bad() const noexcept { return impl_->bad; }

std::size_t SegmentReader::matched_writers() const { return impl_->endpoint.matched_writers(); }

}  // namespace rangesift::dds
