#include "tap/tap_subscriber.hpp"

#include <unistd.h>

#include "iceoryx_hoofs/log/logmanager.hpp"
#include "iceoryx_posh/mepoo/chunk_header.hpp"
#include "iceoryx_posh/popo/untyped_subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"
#include "iceoryx_posh/runtime/posh_runtime.hpp"
#include "tap/roudi.hpp"

namespace rangesift::tap {

const char* event_name(WireKind kind) noexcept {
  switch (kind) {
    case WireKind::fused:
      return "fused";
    case WireKind::segment:
      return "segments";
    case WireKind::result:
      return "results";
    case WireKind::raw:
      return "raw";
  }
  return "?";
}

struct TapSubscriber::Impl {
  std::unique_ptr<iox::popo::UntypedSubscriber> subs[5];  // indexed by WireKind
  std::unique_ptr<iox::popo::WaitSet<>> waitset;
};

namespace {
iox::capro::IdString_t id_string(const std::string& s) { return {iox::cxx::TruncateToCapacity, s.c_str()}; }
std::size_t slot(WireKind k) { return static_cast<std::size_t>(k) % 5; }

int bpp_of(std::uint8_t format) {
  if (format > static_cast<std::uint8_t>(PixelFormat::range_f32)) return 0;
  return bytes_per_pixel(static_cast<PixelFormat>(format));
}

Result<ImageView> image_view(const WireImage& w, std::span<const std::byte> sample, const char* what) {
  const int bpp = bpp_of(w.format);
  if (!image_in_bounds(w, sample.size(), bpp)) {
    return fail(Errc::bad_input, std::string("tap sample: ") + what + " image " + std::to_string(w.width) + "x" +
                                     std::to_string(w.height) + " at offset " + std::to_string(w.offset) +
                                     " does not fit the " + std::to_string(sample.size()) + "-byte sample");
  }
  ImageView v;
  v.meta.camera_id = w.camera_id;
  v.meta.frame_id = w.frame_id;
  v.meta.t_capture_ns = w.t_capture_ns;
  v.meta.t_dequeue_ns = w.t_dequeue_ns;
  v.meta.format = static_cast<PixelFormat>(w.format);
  v.meta.status = w.status <= 3 ? static_cast<FrameStatus>(w.status) : FrameStatus::corrupt;
  v.meta.width = w.width;
  v.meta.height = w.height;
  v.meta.stride = w.width * bpp;
  v.meta.range_unit_mm = w.range_unit_mm;
  v.meta.range_invalid_high = w.range_invalid_high;
  v.pixels = sample.subspan(w.offset, w.bytes);
  return v;
}

template <class T>
Result<const T*> header_of(std::span<const std::byte> sample, WireKind kind) {
  if (sample.size() < sizeof(T)) return fail(Errc::bad_input, "tap sample too short");
  const auto* h = reinterpret_cast<const WireHeader*>(sample.data());
  if (h->magic != kWireMagic || h->version != kWireVersion || h->kind != kind) {
    return fail(Errc::bad_input, "tap sample: wrong magic/version/kind (version " + std::to_string(h->version) +
                                     ", this build reads " + std::to_string(kWireVersion) + ")");
  }
  return reinterpret_cast<const T*>(sample.data());
}
}  // namespace

Result<FusedView> decode_fused(std::span<const std::byte> sample) {
  auto w = header_of<WireFused>(sample, WireKind::fused);
  if (!w) return std::unexpected(w.error());
  auto c = image_view((*w)->colour, sample, "colour");
  if (!c) return std::unexpected(c.error());
  auto r = image_view((*w)->range, sample, "range");
  if (!r) return std::unexpected(r.error());
  return FusedView{*w, *c, *r};
}

Result<RawView> decode_raw(std::span<const std::byte> sample) {
  auto w = header_of<WireRaw>(sample, WireKind::raw);
  if (!w) return std::unexpected(w.error());
  auto i = image_view((*w)->image, sample, "raw");
  if (!i) return std::unexpected(i.error());
  return RawView{*w, *i};
}

Result<SegmentView> decode_segment(std::span<const std::byte> sample) {
  auto w = header_of<WireSegment>(sample, WireKind::segment);
  if (!w) return std::unexpected(w.error());
  SegmentView v{*w, std::nullopt};
  if ((*w)->image.bytes > 0) {
    auto i = image_view((*w)->image, sample, "segment");
    if (!i) return std::unexpected(i.error());
    v.image = *i;
  }
  return v;
}

Result<const WireResult*> decode_result(std::span<const std::byte> sample) {
  auto w = header_of<WireResult>(sample, WireKind::result);
  if (!w) return std::unexpected(w.error());
  if ((*w)->entry_count > kMaxResults || (*w)->stage_count > kMaxStages) {
    return fail(Errc::bad_input, "tap result sample: counts out of range");
  }
  return *w;
}

Sample::Sample(Sample&& o) noexcept
    : sub_(std::exchange(o.sub_, nullptr)), data_(std::exchange(o.data_, nullptr)), size_(o.size_) {}
Sample& Sample::operator=(Sample&& o) noexcept {
  if (this != &o) {
    this->~Sample();
    sub_ = std::exchange(o.sub_, nullptr);
    data_ = std::exchange(o.data_, nullptr);
    size_ = o.size_;
  }
  return *this;
}
Sample::~Sample() {
  if (sub_ != nullptr && data_ != nullptr) static_cast<iox::popo::UntypedSubscriber*>(sub_)->release(data_);
  sub_ = nullptr;
  data_ = nullptr;
}

TapSubscriber::TapSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TapSubscriber::~TapSubscriber() = default;

Result<std::unique_ptr<TapSubscriber>> TapSubscriber::create(const SubscribeOptions& options) {
  if (!roudi_present()) {
    return fail(Errc::not_found, "RouDi (iox-roudi) is not running: start it (see config/systemd/) and the daemon");
  }
  if (options.queue_depth == 0 || options.queue_depth > iox::MAX_SUBSCRIBER_QUEUE_CAPACITY) {
    return fail(Errc::invalid_argument, "tap queue depth " + std::to_string(options.queue_depth) + " out of range");
  }
  const std::string name =
      options.runtime_name.empty() ? "rangesift-tap-" + std::to_string(::getpid()) : options.runtime_name;
  iox::log::LogManager::GetLogManager().SetDefaultLogLevel(iox::log::LogLevel::kWarn);
  iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
  auto impl = std::make_unique<Impl>();
  impl->waitset = std::make_unique<iox::popo::WaitSet<>>();
  for (WireKind k : options.kinds) {
    iox::popo::SubscriberOptions so;
    so.queueCapacity = options.queue_depth;
    so.historyRequest = 0;
    so.queueFullPolicy = iox::popo::QueueFullPolicy::DISCARD_OLDEST_DATA;
    auto sub = std::make_unique<iox::popo::UntypedSubscriber>(
        iox::capro::ServiceDescription(id_string(kServiceName), id_string(options.instance), id_string(event_name(k))),
        so);
    if (impl->waitset->attachState(*sub, iox::popo::SubscriberState::HAS_DATA).has_error()) {
      return fail(Errc::internal, "tap: cannot attach subscriber to the wait set");
    }
    impl->subs[slot(k)] = std::move(sub);
  }
  return std::make_unique<TapSubscriber>(std::move(impl));
}

std::optional<Sample> TapSubscriber::take(WireKind kind) noexcept {
  auto& sub = impl_->subs[slot(kind)];
  if (!sub) return std::nullopt;
  auto r = sub->take();
  if (r.has_error()) return std::nullopt;
  const void* p = r.value();
  const auto* chunk = iox::mepoo::ChunkHeader::fromUserPayload(p);
  return Sample(sub.get(), static_cast<const std::byte*>(p), chunk->userPayloadSize());
}

bool TapSubscriber::wait(Nanos timeout_ns) noexcept {
  auto triggered =
      impl_->waitset->timedWait(iox::units::Duration::fromNanoseconds(static_cast<std::uint64_t>(timeout_ns)));
  return !triggered.empty();
}

bool TapSubscriber::connected(WireKind kind) const noexcept {
  const auto& sub = impl_->subs[slot(kind)];
  return sub && sub->getSubscriptionState() == iox::SubscribeState::SUBSCRIBED;
}

}  // namespace rangesift::tap
