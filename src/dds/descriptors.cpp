#include "dds/descriptors.hpp"

#include <dds/dds.h>

#include "Descriptors.h"  // idlc output (build tree)
#include "dds/endpoints.hpp"
#include "dds/internal.hpp"
#include "dds/qos.hpp"
#include "dds/segments.hpp"

namespace rangesift::dds {
namespace {

using Sample = rangesift_msgs_msg_dds__Descriptors_;

}  // namespace

struct DescriptorWriter::Impl {
  WriterEndpoint endpoint;
};

Result<DescriptorWriter> DescriptorWriter::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto impl = std::make_unique<Impl>();
  const Qos qos = segments_qos(kSegmentHistory);  // as segments: best-effort, freshest wins
  if (auto st =
          impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Descriptors__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
  return DescriptorWriter(std::move(impl));
}

DescriptorWriter::DescriptorWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DescriptorWriter::DescriptorWriter(DescriptorWriter&&) noexcept = default;
DescriptorWriter& DescriptorWriter::operator=(DescriptorWriter&&) noexcept = default;
DescriptorWriter::~DescriptorWriter() = default;

Status DescriptorWriter::publish(const DescriptorSample& in) {
  if (auto why = descriptor_sample_problem(in.count, in.descriptors.size(), in.xy.size()); !why.empty())
    return fail(Errc::invalid_argument, "dds: descriptors of segment " + std::to_string(in.sid) + ": " + why);
  Sample s{};
  copy_sample_fields(in, s);
  s.count = in.count;
  // Borrowed for the write only (_release false: Cyclone does not free them).
  s.descriptors._buffer = const_cast<std::uint8_t*>(in.descriptors.data());
  s.descriptors._length = s.descriptors._maximum = static_cast<std::uint32_t>(in.descriptors.size());
  s.descriptors._release = false;
  s.xy._buffer = const_cast<float*>(in.xy.data());
  s.xy._length = s.xy._maximum = static_cast<std::uint32_t>(in.xy.size());
  s.xy._release = false;
  if (const dds_return_t rc = dds_write(impl_->endpoint.writer(), &s); rc < 0)
    return fail(Errc::io, std::string("dds: descriptors write: ") + dds_strretcode(rc));
  return {};
}

std::size_t DescriptorWriter::matched_readers() const { return impl_->endpoint.matched_readers(); }

struct DescriptorReader::Impl {
  ReaderEndpoint endpoint;
  std::uint64_t bad = 0;
  std::string last_problem;
};

Result<DescriptorReader> DescriptorReader::open(std::shared_ptr<Participant> participant, const std::string& topic) {
  auto impl = std::make_unique<Impl>();
  const Qos qos = segments_qos(kSegmentHistory);
  if (auto st =
          impl->endpoint.open(std::move(participant), rangesift_msgs_msg_dds__Descriptors__desc, topic, qos.get());
      !st)
    return std::unexpected(st.error());
  return DescriptorReader(std::move(impl));
}

DescriptorReader::DescriptorReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DescriptorReader::DescriptorReader(DescriptorReader&&) noexcept = default;
DescriptorReader& DescriptorReader::operator=(DescriptorReader&&) noexcept = default;
DescriptorReader::~DescriptorReader() = default;

Status DescriptorReader::take(std::vector<DescriptorSample>& out, Nanos timeout_ns) {
  out.clear();
  return impl_->endpoint.reader().take<8>(timeout_ns, [&](const void* sample) {
    const Sample& s = *static_cast<const Sample*>(sample);
    // Length-checked before anything is copied: the sequences' lengths must be what `count` says.
    if (auto why = descriptor_sample_problem(s.count, s.descriptors._length, s.xy._length); !why.empty()) {
      ++impl_->bad;
      impl_->last_problem = "segment " + std::to_string(s.sid) + ": " + why;
      return;
    }
    DescriptorSample o;
    copy_sample_fields(s, o);
    o.count = s.count;
    o.descriptors.assign(s.descriptors._buffer, s.descriptors._buffer + s.descriptors._length);
    o.xy.assign(s.xy._buffer, s.xy._buffer + s.xy._length);
    out.push_back(std::move(o));
  });
}

std::uint64_t DescriptorReader::bad() const noexcept { return impl_->bad; }
std::string DescriptorReader::last_problem() const { return impl_->last_problem; }

std::size_t DescriptorReader::matched_writers() const { return impl_->endpoint.matched_writers(); }

}  // namespace rangesift::dds
