#include "tap/iceoryx_tap.hpp"

#include <unistd.h>

#include <cstring>
#include <new>

#include "base/log.hpp"
#include "iceoryx_hoofs/log/logmanager.hpp"
#include "iceoryx_posh/internal/runtime/ipc_interface_base.hpp"
#include "iceoryx_posh/internal/runtime/ipc_message.hpp"
#include "iceoryx_posh/popo/untyped_publisher.hpp"
#include "iceoryx_posh/runtime/posh_runtime.hpp"

namespace rangesift::tap {

struct IceoryxTapSink::Publishers {
  std::unique_ptr<iox::popo::UntypedPublisher> fused, raw, segments, results;
};

namespace {

iox::capro::IdString_t id_string(const std::string& s) { return {iox::cxx::TruncateToCapacity, s.c_str()}; }

std::unique_ptr<iox::popo::UntypedPublisher> make_publisher(const std::string& instance, const char* event) {
  iox::popo::PublisherOptions options;
  options.historyCapacity = 0;  // a late subscriber waits for the next frame; nothing is kept for it
  options.subscriberTooSlowPolicy = iox::popo::ConsumerTooSlowPolicy::DISCARD_OLDEST_DATA;
  return std::make_unique<iox::popo::UntypedPublisher>(
      iox::capro::ServiceDescription(id_string(kServiceName), id_string(instance), id_string(event)), options);
}

WireImage wire_image(const FrameMeta& m, std::uint32_t offset) {
  WireImage w;
  w.frame_id = m.frame_id;
  w.t_capture_ns = m.t_capture_ns;
  w.t_dequeue_ns = m.t_dequeue_ns;
  w.camera_id = m.camera_id;
  w.format = static_cast<std::uint8_t>(m.format);
  w.status = static_cast<std::uint8_t>(m.status);
  w.range_invalid_high = m.range_invalid_high;
  w.width = m.width;
  w.height = m.height;
  w.range_unit_mm = m.range_unit_mm;
  w.offset = offset;
  w.bytes = static_cast<std::uint32_t>(static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height) *
                                       static_cast<std::size_t>(bytes_per_pixel(m.format)));
  return w;
}

std::size_t packed_bytes(const FrameMeta& m) {
  return static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height) *
         static_cast<std::size_t>(bytes_per_pixel(m.format));
}

// Copies rows of `stride` bytes into packed rows at `dst`; false if the source is too small.
bool pack_rows(std::byte* dst, const FrameMeta& m, std::span<const std::byte> src) {
  const std::size_t row = static_cast<std::size_t>(m.width) * static_cast<std::size_t>(bytes_per_pixel(m.format));
  const std::size_t stride = m.stride > 0 ? static_cast<std::size_t>(m.stride) : row;
  const auto rows = static_cast<std::size_t>(m.height);
  if (rows == 0) return true;
  if (stride < row || src.size() < stride * (rows - 1) + row) return false;
  if (stride == row) {
    std::memcpy(dst, src.data(), row * rows);
  } else {
    for (std::size_t y = 0; y < rows; ++y) std::memcpy(dst + y * row, src.data() + y * stride, row);
  }
  return true;
}

constexpr std::size_t align8(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

}  // namespace

IceoryxTapSink::IceoryxTapSink(Key, const TapOptions& options, std::uint64_t max_payload)
    : options_(options), max_payload_(max_payload), pubs_(std::make_unique<Publishers>()) {
  if (options_.runtime_name.empty()) options_.runtime_name = options_.instance + "-" + std::to_string(::getpid());
  worker_ = std::thread([this] { run(); });
}

IceoryxTapSink::~IceoryxTapSink() {
  stop_.store(true);
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  // Publishers (if any) are destroyed here; the runtime itself lives until process exit (iceoryx singleton).
}

Result<std::unique_ptr<IceoryxTapSink>> IceoryxTapSink::create(const TapOptions& options) {
  auto pools = read_roudi_mempools(options.roudi_config);
  if (!pools) return std::unexpected(pools.error().context("taps"));
  const std::uint64_t max_payload = largest_payload(*pools);
  const std::uint64_t fused = align8(sizeof(WireFused)) + options.max_fused_image_bytes;
  if (fused > max_payload) {
    return fail(Errc::invalid_argument, "taps: " + options.roudi_config + ": a fused sample needs " +
                                            std::to_string(fused) + " bytes, the largest mempool takes " +
                                            std::to_string(max_payload) + ": add a larger [[segment.mempool]]");
  }
  const std::uint64_t segment = align8(sizeof(WireSegment)) + options.max_segment_image_bytes;
  if (segment > max_payload) {
    return fail(Errc::invalid_argument, "taps: " + options.roudi_config + ": a segment sample needs " +
                                            std::to_string(segment) + " bytes, the largest mempool takes " +
                                            std::to_string(max_payload));
  }
  return std::make_unique<IceoryxTapSink>(Key{}, options, max_payload);
}

TapStats IceoryxTapSink::stats() const noexcept {
  return {published_.load(), dropped_.load(), loan_failed_.load(), too_large_.load()};
}

void IceoryxTapSink::attach() noexcept {
  // Registration answers within milliseconds when RouDi is up (checked just before). iceoryx's own log would print
  // a line per failed loan (pool exhausted by slow subscribers): our counters and rate-limited lines say it.
  iox::log::LogManager::GetLogManager().SetDefaultLogLevel(iox::log::LogLevel::kFatal);
  iox::runtime::PoshRuntime::initRuntime(
      iox::RuntimeName_t(iox::cxx::TruncateToCapacity, options_.runtime_name.c_str()));
  pubs_->fused = make_publisher(options_.instance, "fused");
  pubs_->raw = make_publisher(options_.instance, "raw");
  pubs_->segments = make_publisher(options_.instance, "segments");
  pubs_->results = make_publisher(options_.instance, "results");
}

void IceoryxTapSink::run() noexcept {
  bool said_absent = false;
  bool said_lost = false;
  bool registered = false;
  Nanos next_probe = 0;
  while (!stop_.load()) {
    const Nanos now = monotonic_ns();
    if (now >= next_probe || (roudi_stopping_.load() && live_.load())) {
      next_probe = now + options_.retry_ns;
      const bool present = roudi_present();
      if (!registered && present) {
        attach();
        registered = true;
        live_.store(true, std::memory_order_release);
        RS_LOG(notice, "tap", "attached to RouDi as '%s': taps on (instance '%s')", options_.runtime_name.c_str(),
               options_.instance.c_str());
      } else if (!registered && !said_absent) {
        RS_LOG(notice, "tap", "RouDi not running: pipeline runs without taps, attaching when it starts");
        said_absent = true;
      } else if (registered && roudi_stopping_.load() && live_.load()) {
        // Leave RouDi the way PoshRuntime's destructor does, so RouDi's shutdown does not SIGKILL us later.
        live_.store(false, std::memory_order_release);
        iox::runtime::IpcMessage request;
        request << iox::runtime::IpcMessageTypeToString(iox::runtime::IpcMessageType::TERMINATION)
                << options_.runtime_name;
        iox::runtime::IpcMessage answer;
        const bool ok = iox::runtime::PoshRuntime::getInstance().sendRequestToRouDi(request, answer);
        RS_LOG(warning, "tap", "RouDi is shutting down: taps off, %s", ok ? "left RouDi" : "could not leave RouDi");
        said_lost = true;
      } else if (registered && !present && live_.load()) {
        live_.store(false, std::memory_order_release);
        if (!said_lost) {
          RS_LOG(warning, "tap", "RouDi went away: taps off (iceoryx 2.0 re-registers only on the next daemon start)");
          said_lost = true;
        }
      }
    }
    // Frames handed over by the stages: copy them into loaned chunks here, off the pipeline threads.
    const auto epoch = wake_.epoch();
    for (;;) {
      Job job;
      {
        std::lock_guard lock(jobs_mutex_);
        if (job_count_ == 0) break;
        job = std::move(jobs_[job_head_]);
        job_head_ = (job_head_ + 1) % kPending;
        --job_count_;
      }
      if (live_.load(std::memory_order_acquire)) publish_job(job);
    }
    wake_.wait(epoch, std::min<Nanos>(options_.retry_ns, 100'000'000));
  }
}

void IceoryxTapSink::on_roudi_shutdown() noexcept {
  roudi_stopping_.store(true);
  wake_.notify_all();
}

void IceoryxTapSink::push_job(Job&& job) noexcept {
  std::unique_lock lock(jobs_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;  // the worker is taking jobs right now: drop rather than wait
  }
  if (job_count_ == kPending) {
    jobs_[job_head_] = Job{};  // evict the oldest (returns its buffers to the pool)
    job_head_ = (job_head_ + 1) % kPending;
    --job_count_;
    dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  jobs_[(job_head_ + job_count_) % kPending] = std::move(job);
  ++job_count_;
  lock.unlock();
  wake_.notify();
}

void IceoryxTapSink::on_fused(std::uint64_t fused_id, const PooledBuffer& colour, const PooledBuffer& range) noexcept {
  if (!live_.load(std::memory_order_acquire) || !colour || !range) return;
  push_job(Job{WireKind::fused, fused_id, colour.share(), range.share()});
}

void IceoryxTapSink::on_raw(std::uint16_t stream_id, const PooledBuffer& frame) noexcept {
  if (!live_.load(std::memory_order_acquire) || !frame) return;
  push_job(Job{WireKind::raw, stream_id, frame.share(), PooledBuffer{}});
}

void IceoryxTapSink::publish_job(Job& job) noexcept {
  if (job.kind == WireKind::fused) {
    publish_fused(job.id, job.a.meta(), job.a.data(), job.b.meta(), job.b.data());
  } else {
    std::lock_guard lock(raw_mutex_);
    publish_raw(static_cast<std::uint16_t>(job.id), job.a.meta(), job.a.data());
  }
}

void IceoryxTapSink::on_fused_copy(std::uint64_t fused_id, const FrameMeta& colour,
                                   std::span<const std::byte> colour_pixels, const FrameMeta& range,
                                   std::span<const std::byte> range_pixels) noexcept {
  if (!live_.load(std::memory_order_acquire)) return;
  publish_fused(fused_id, colour, colour_pixels, range, range_pixels);
}

void IceoryxTapSink::on_raw_copy(std::uint16_t stream_id, const FrameMeta& meta,
                                 std::span<const std::byte> pixels) noexcept {
  if (!live_.load(std::memory_order_acquire)) return;
  std::unique_lock lock(raw_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  publish_raw(stream_id, meta, pixels);
}

void IceoryxTapSink::publish_fused(std::uint64_t fused_id, const FrameMeta& c, std::span<const std::byte> cpix,
                                   const FrameMeta& r, std::span<const std::byte> rpix) noexcept {
  const std::size_t c_off = align8(sizeof(WireFused));
  const std::size_t r_off = align8(c_off + packed_bytes(c));
  const std::size_t total = r_off + packed_bytes(r);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto loan = pubs_->fused->loan(static_cast<std::uint32_t>(total), 8);
  if (loan.has_error()) {
    loan_failed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto* base = static_cast<std::byte*>(loan.value());
  WireFused head;
  head.header.kind = WireKind::fused;
  head.header.sequence = seq_fused_++;
  head.fused_id = fused_id;
  head.colour = wire_image(c, static_cast<std::uint32_t>(c_off));
  head.range = wire_image(r, static_cast<std::uint32_t>(r_off));
  if (!pack_rows(base + c_off, c, cpix) || !pack_rows(base + r_off, r, rpix)) {
    pubs_->fused->release(loan.value());
    return;
  }
  head.header.t_publish_ns = monotonic_ns();
  std::memcpy(base, &head, sizeof head);
  pubs_->fused->publish(loan.value());
  published_.fetch_add(1, std::memory_order_relaxed);
}

void IceoryxTapSink::publish_raw(std::uint16_t stream_id, const FrameMeta& m, std::span<const std::byte> pix) noexcept {
  const std::size_t off = align8(sizeof(WireRaw));
  const std::size_t total = off + packed_bytes(m);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto loan = pubs_->raw->loan(static_cast<std::uint32_t>(total), 8);
  if (loan.has_error()) {
    loan_failed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto* base = static_cast<std::byte*>(loan.value());
  WireRaw head;
  head.header.kind = WireKind::raw;
  head.header.sequence = seq_raw_++;
  head.stream_id = stream_id;
  head.image = wire_image(m, static_cast<std::uint32_t>(off));
  if (!pack_rows(base + off, m, pix)) {
    pubs_->raw->release(loan.value());
    return;
  }
  head.header.t_publish_ns = monotonic_ns();
  std::memcpy(base, &head, sizeof head);
  pubs_->raw->publish(loan.value());
  published_.fetch_add(1, std::memory_order_relaxed);
}

void IceoryxTapSink::on_segment(const SegmentInfo& s) noexcept {
  if (!live_.load(std::memory_order_acquire)) return;
  const std::size_t off = align8(sizeof(WireSegment));
  const bool has_image = s.image.meta != nullptr && !s.image.pixels.empty();
  const std::size_t total = off + (has_image ? packed_bytes(*s.image.meta) : 0);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto loan = pubs_->segments->loan(static_cast<std::uint32_t>(total), 8);
  if (loan.has_error()) {
    loan_failed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto* base = static_cast<std::byte*>(loan.value());
  WireSegment w;
  w.header.kind = WireKind::segment;
  w.header.sequence = seq_segment_++;
  w.fused_id = s.fused_id;
  w.sid = s.sid;
  w.bin = s.bin;
  w.range_min_m = s.range_min_m;
  w.range_max_m = s.range_max_m;
  w.distance_m = s.distance_m;
  w.box[0] = s.box.x;
  w.box[1] = s.box.y;
  w.box[2] = s.box.width;
  w.box[3] = s.box.height;
  w.pixel_count = s.pixel_count;
  if (has_image) {
    w.image = wire_image(*s.image.meta, static_cast<std::uint32_t>(off));
    if (!pack_rows(base + off, *s.image.meta, s.image.pixels)) {
      w.image = WireImage{};
    }
  }
  w.header.t_publish_ns = monotonic_ns();
  std::memcpy(base, &w, sizeof w);
  pubs_->segments->publish(loan.value());
  published_.fetch_add(1, std::memory_order_relaxed);
}

void IceoryxTapSink::on_result(const ResultInfo& r) noexcept {
  if (!live_.load(std::memory_order_acquire)) return;
  auto loan = pubs_->results->loan(sizeof(WireResult), 8);
  if (loan.has_error()) {
    loan_failed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Constructed in the chunk: WireResult is large (results + stage table), not worth a stack copy.
  auto* w = new (loan.value()) WireResult{};
  w->header.kind = WireKind::result;
  w->header.sequence = seq_result_++;
  w->fused_id = r.fused_id;
  w->t_capture_ns = r.t_capture_ns;
  w->t_result_ns = r.t_result_ns;
  w->entry_count = static_cast<std::uint32_t>(std::min(r.entries.size(), kMaxResults));
  for (std::uint32_t i = 0; i < w->entry_count; ++i) {
    const auto& e = r.entries[i];
    auto& o = w->entries[i];
    o.sid = e.sid;
    o.box[0] = e.box.x;
    o.box[1] = e.box.y;
    o.box[2] = e.box.width;
    o.box[3] = e.box.height;
    o.distance_m = e.distance_m;
    o.votes = e.votes;
    copy_name(o.object, sizeof o.object, e.object);
  }
  w->stage_count = static_cast<std::uint32_t>(std::min(r.stages.size(), kMaxStages));
  for (std::uint32_t i = 0; i < w->stage_count; ++i) {
    const auto& st = r.stages[i];
    auto& o = w->stages[i];
    copy_name(o.name, sizeof o.name, st.name);
    o.fps = static_cast<float>(st.perf.fps);
    o.p50_ms = static_cast<float>(ns_to_ms(st.perf.work.p50));
    o.p99_ms = static_cast<float>(ns_to_ms(st.perf.work.p99));
    o.max_ms = static_cast<float>(ns_to_ms(st.perf.work.max));
    o.cycles = st.perf.cycles;
    o.drops = st.perf.drops;
  }
  w->header.t_publish_ns = monotonic_ns();
  pubs_->results->publish(loan.value());
  published_.fetch_add(1, std::memory_order_relaxed);
}

std::unique_ptr<TapSink> make_tap_sink(const TapOptions& options, bool enabled) {
  if (!enabled) return std::make_unique<TapSink>();
  auto sink = IceoryxTapSink::create(options);
  if (!sink) {
    RS_LOG(err, "tap", "%s: running without taps", sink.error().message().c_str());
    return std::make_unique<TapSink>();
  }
  return std::move(*sink);
}

}  // namespace rangesift::tap
