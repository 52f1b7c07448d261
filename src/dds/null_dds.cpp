// Built without Cyclone DDS (RANGESIFT_WITH_DDS=OFF): every open() says so; nothing else is reachable.
#include "dds/descriptors.hpp"
#include "dds/detections.hpp"
#include "dds/segments.hpp"
#include "dds/worker_link.hpp"

namespace rangesift::dds {
namespace {
auto unsupported() { return fail(Errc::unsupported, "dds: this build has no Cyclone DDS (RANGESIFT_WITH_DDS=OFF)"); }
}  // namespace

bool available() noexcept { return false; }
Result<std::shared_ptr<Participant>> Participant::open(const config::DdsSection&) { return unsupported(); }
Participant::~Participant() = default;

struct DetectionWriter::Impl {};
Result<DetectionWriter> DetectionWriter::open(std::shared_ptr<Participant>, const std::string&, Nanos, Liveliness) {
  return unsupported();
}
DetectionWriter::DetectionWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DetectionWriter::DetectionWriter(DetectionWriter&&) noexcept = default;
DetectionWriter& DetectionWriter::operator=(DetectionWriter&&) noexcept = default;
DetectionWriter::~DetectionWriter() = default;
Status DetectionWriter::publish(const net::ResultDatagram&, std::string_view) { return unsupported(); }
Status DetectionWriter::assert_alive() { return unsupported(); }
std::size_t DetectionWriter::matched_readers() const { return 0; }
std::string DetectionWriter::type_name() const { return {}; }
std::string DetectionWriter::topic_name() const { return {}; }
std::uint64_t DetectionWriter::endpoint_id() const { return 0; }

struct DetectionReader::Impl {};
Result<DetectionReader> DetectionReader::open(std::shared_ptr<Participant>, const std::string&) {
  return unsupported();
}
DetectionReader::DetectionReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DetectionReader::DetectionReader(DetectionReader&&) noexcept = default;
DetectionReader& DetectionReader::operator=(DetectionReader&&) noexcept = default;
DetectionReader::~DetectionReader() = default;
Status DetectionReader::take(std::vector<Detection>& out, Nanos) {
  out.clear();
  return unsupported();
}
std::size_t DetectionReader::matched_writers() const { return 0; }
std::size_t DetectionReader::live_writers() const { return 0; }

struct SegmentWriter::Impl {};
Result<SegmentWriter> SegmentWriter::open(std::shared_ptr<Participant>, const std::string&) { return unsupported(); }
SegmentWriter::SegmentWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SegmentWriter::SegmentWriter(SegmentWriter&&) noexcept = default;
SegmentWriter& SegmentWriter::operator=(SegmentWriter&&) noexcept = default;
SegmentWriter::~SegmentWriter() = default;
Status SegmentWriter::publish(const SegmentSample&) { return unsupported(); }
std::size_t SegmentWriter::matched_readers() const { return 0; }

struct SegmentReader::Impl {};
Result<SegmentReader> SegmentReader::open(std::shared_ptr<Participant>, const std::string&) { return unsupported(); }
SegmentReader::SegmentReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SegmentReader::SegmentReader(SegmentReader&&) noexcept = default;
SegmentReader& SegmentReader::operator=(SegmentReader&&) noexcept = default;
SegmentReader::~SegmentReader() = default;
Status SegmentReader::take(std::vector<SegmentSample>& out, Nanos) {
  out.clear();
  return unsupported();
}
std::uint64_t SegmentReader::bad() const noexcept { return 0; }
std::size_t SegmentReader::matched_writers() const { return 0; }

struct DescriptorWriter::Impl {};
Result<DescriptorWriter> DescriptorWriter::open(std::shared_ptr<Participant>, const std::string&) {
  return unsupported();
}
DescriptorWriter::DescriptorWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DescriptorWriter::DescriptorWriter(DescriptorWriter&&) noexcept = default;
DescriptorWriter& DescriptorWriter::operator=(DescriptorWriter&&) noexcept = default;
DescriptorWriter::~DescriptorWriter() = default;
Status DescriptorWriter::publish(const DescriptorSample&) { return unsupported(); }
std::size_t DescriptorWriter::matched_readers() const { return 0; }

struct DescriptorReader::Impl {};
Result<DescriptorReader> DescriptorReader::open(std::shared_ptr<Participant>, const std::string&) {
  return unsupported();
}
DescriptorReader::DescriptorReader(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DescriptorReader::DescriptorReader(DescriptorReader&&) noexcept = default;
DescriptorReader& DescriptorReader::operator=(DescriptorReader&&) noexcept = default;
DescriptorReader::~DescriptorReader() = default;
Status DescriptorReader::take(std::vector<DescriptorSample>& out, Nanos) {
  out.clear();
  return unsupported();
}
std::uint64_t DescriptorReader::bad() const noexcept { return 0; }
std::string DescriptorReader::last_problem() const { return {}; }
std::size_t DescriptorReader::matched_writers() const { return 0; }

struct WorkerLink::Impl {};
Result<WorkerLink> WorkerLink::open(std::shared_ptr<Participant>, WorkerRole) { return unsupported(); }
WorkerLink::WorkerLink(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
WorkerLink::WorkerLink(WorkerLink&&) noexcept = default;
WorkerLink& WorkerLink::operator=(WorkerLink&&) noexcept = default;
WorkerLink::~WorkerLink() = default;
void WorkerLink::live_workers(std::vector<std::uint64_t>& out) { out.clear(); }
Status WorkerLink::send(const SegmentSample&) { return unsupported(); }
Status WorkerLink::send(const DescriptorSample&) { return unsupported(); }
WorkerRole WorkerLink::role() const noexcept { return WorkerRole::sifter; }
Status WorkerLink::take(std::vector<Detection>&, Nanos) { return unsupported(); }

}  // namespace rangesift::dds
