#include "daemon/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <thread>
#include <variant>

#include "base/log.hpp"
#include "base/pool.hpp"
#include "base/resident.hpp"
#include "base/thread.hpp"
#include "daemon/camera_factory.hpp"
#include "daemon/stage_options.hpp"
#include "daemon/synthetic_camera.hpp"
#include "daemon/usb_wiring.hpp"
#include "db/database.hpp"
#include "dds/detections.hpp"
#include "dds/worker_link.hpp"
#include "fusion/fuser.hpp"
#include "ipc/freshest_ring.hpp"
#include "ipc/spsc_ring.hpp"
#include "net/protocol.hpp"
#include "net/udp.hpp"
#include "search/searcher.hpp"
#include "segment/rescaler.hpp"
#include "segment/segmenter.hpp"
#include "sift/sifter.hpp"

namespace rangesift::daemon {
namespace {

constexpr Nanos kPollNs = 5'000'000;  // every blocking wait is bounded: a stage beats and sees stop within 5 ms
// How long a full lossless edge holds its producer before it drops. Long enough for a consumer descheduled on a loaded
// machine (the 10^6-frame soak at load ~10 saw 49 drops in 37 min with 20 ms), short enough that a stuck consumer's
// own stall detection, not this wait, is what reports it; a stop ends the wait at once.
constexpr Nanos kLosslessWaitNs = 200'000'000;

// 8-byte ring tokens (FreshestRing needs lock-free atomics).
struct FrameToken {
  std::uint32_t index;
  std::uint32_t frame_id_low;
};
struct PairToken {
  std::uint32_t colour;
  std::uint32_t range;
};
using JobToken = std::uint32_t;

// An edge whose kind (lossless or freshest) comes from the thread table. Lossless refuses when full (the item
// is counted as a drop by the producer); freshest evicts the oldest and hands it back.
template <class T>
class Edge {
 public:
  explicit Edge(const config::ThreadSpec& spec) {
    const auto depth = static_cast<std::size_t>(spec.queue_depth);
    const Nanos window = static_cast<Nanos>(spec.spin_us) * 1000;
    if (spec.queue_kind == config::QueueKind::freshest) {
      ring_.template emplace<1>(depth).anticipate(window);
    } else {
      ring_.template emplace<2>(depth).anticipate(window);
    }
  }
  // Returns an entry the caller must dispose of (evicted oldest, or `item` itself when a lossless ring is full).
  std::optional<T> push(T item) noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->push(item).evicted;
    auto& s = std::get<2>(ring_);
    if (s.try_push(item)) return std::nullopt;
    refused_.fetch_add(1, std::memory_order_relaxed);
    return item;
  }
  // As push, but a full lossless ring is retried for up to max_wait (calling beat() between tries, so the stage's
  // heartbeat stays fresh; beat() returning false, e.g. on stop, ends the wait): a consumer descheduled for a moment
  // on a busy machine then slows the producer, whose own freshest input drops instead (the policy), rather than
  // losing work already done.
  template <class Beat>
  std::optional<T> push_patiently(T item, Nanos max_wait, Beat&& beat) noexcept {
    if (std::holds_alternative<ipc::FreshestRing<T>>(ring_)) return push(item);
    auto& s = std::get<2>(ring_);
    const Nanos end = monotonic_ns() + max_wait;
    while (!s.try_push(item)) {
      if (!beat() || monotonic_ns() >= end) {
        refused_.fetch_add(1, std::memory_order_relaxed);
        return item;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    return std::nullopt;
  }
  std::optional<T> pop_wait(Nanos timeout) noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->pop_wait(timeout);
    return std::get<2>(ring_).pop_wait(timeout);
  }
  std::optional<T> try_pop() noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->try_pop();
    return std::get<2>(ring_).try_pop();
  }
  void wake() noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->wake();
    std::get<2>(ring_).wake();
  }
  [[nodiscard]] std::size_t size() const noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->size();
    return std::get<2>(ring_).size();
  }
  [[nodiscard]] std::size_t capacity() const noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->capacity();
    return std::get<2>(ring_).capacity();
  }
  [[nodiscard]] std::uint64_t drops() const noexcept {
    if (auto* f = std::get_if<1>(&ring_)) return f->drops();
    return refused_.load(std::memory_order_relaxed);
  }

 private:
  std::variant<std::monostate, ipc::FreshestRing<T>, ipc::SpscRing<T>> ring_;
  std::atomic<std::uint64_t> refused_{0};
};

// What travels with a segment from the segment stage to the broadcast stage (indexed by job pool slot).
struct Job {
  std::uint64_t sid = 0, frame_id = 0;
  cv::Rect box;
  float range_mm = 0, scale = 1;
  Nanos t_capture_ns = 0;
  std::uint32_t flags = 0;
  sift::Features features;
  std::int32_t object_id = -1, runner_up_id = -1;
  std::uint32_t votes = 0, runner_up_votes = 0;
  bool remote = false;                   // answered by a remote worker: `features` is not this segment's
  std::uint32_t remote_descriptors = 0;  // the worker's descriptor count
  std::string remote_name;  // the object's name in the worker's database (the board's may lack it); reserved once
};

// The segment's own fields, which the result datagram and the segment sent to a worker both carry.
template <class Out>
void copy_segment_fields(const Job& job, Out& out) {
  out.sid = job.sid;
  out.frame_id = job.frame_id;
  out.box_x = job.box.x;
  out.box_y = job.box.y;
  out.box_w = job.box.width;
  out.box_h = job.box.height;
  out.range_mm = job.range_mm;
  out.scale = job.scale;
  out.t_capture_ns = job.t_capture_ns;
  out.flags = job.flags;
}

// [offload] remote: a segment sent to a worker and not answered yet (the offload stage's own table).
struct InFlight {
  std::uint32_t slot = 0;
  std::uint64_t sid = 0, worker = 0;
  Nanos sent_ns = 0;
  int attempts = 0;  // sends so far; one re-send to another worker, then on board
};
struct RemoteWorker {
  std::uint64_t id = 0;
  int in_flight = 0;
  Nanos shunned_until = 0;  // missed a deadline: no new segments until then
};
constexpr Nanos kOffloadWaitNs = 1'000'000;     // the offload stage's wait on either input (segments, answers)
constexpr Nanos kWorkerRefreshNs = 20'000'000;  // how often the live-worker table is read from DDS

Status validate_stage_options(const config::Config& cfg, const config::RuntimeParams& p, const db::Database& db,
                              const Intrinsics& colour, const Intrinsics& range) {
  if (auto st = sift::validate(make_sift_options(cfg, p)); !st) return std::unexpected(st.error().context("sift"));
  if (auto st = segment::validate(make_segmenter_options(cfg, p)); !st)
    return std::unexpected(st.error().context("segment"));
  if (auto st = segment::validate(make_calibration(cfg, colour, range), cv::Size(colour.width, colour.height),
                                  cv::Size(range.width, range.height));
      !st) {
    return std::unexpected(st.error().context("calibration"));
  }
  if (auto st = segment::validate(make_rescale_options(cfg, p, db)); !st)
    return std::unexpected(st.error().context("rescale"));
  if (auto st = search::validate(make_search_options(cfg, p)); !st)
    return std::unexpected(st.error().context("search"));
  return {};
}

// Logs one warning per pipeline (`warned` is the pipeline's flag) when pinning or RT priority is refused.
void setup_thread(const std::string& name, const config::ThreadSpec& spec, std::atomic<bool>& warned, int worker = -1) {
  (void)set_current_thread_name(name);
  std::vector<int> cpus = spec.cpus;
  if (worker >= 0 && !cpus.empty()) cpus = {spec.cpus[static_cast<std::size_t>(worker) % spec.cpus.size()]};
  auto pin = pin_current_thread(cpus);
  auto rt = spec.priority > 0 ? set_current_thread_fifo(spec.priority) : Status{};
  if ((!pin || !rt) && !warned.exchange(true)) {
    const Error& e = !pin ? pin.error() : rt.error();
    RS_LOG(warning, "daemon",
           "real-time set-up refused (%s, first seen on thread %s): running without CPU pinning/"
           "SCHED_FIFO where refused",
           e.message().c_str(), name.c_str());
  }
}

}  // namespace

struct Pipeline::Impl {
  config::Config cfg;
  record::PlaybackSessions playback;  // recordings shared by the playback cameras
  Tap null_tap;
  Tap* tap = &null_tap;
  std::atomic<bool> stopping{false};
  std::atomic<bool> rt_warned{false};  // pinning/RT refusal already logged

  // Runtime parameters (SIGHUP): a generation counter each stage polls, the values under a mutex.
  mutable std::mutex params_mu;
  config::RuntimeParams params;
  std::atomic<std::uint32_t> params_gen{0};

  std::optional<db::Database> database;
  std::shared_ptr<const Scene> scene;
  Intrinsics colour_k, range_k;  // synthetic only (ground truth, calibration)

  std::unique_ptr<UsbWiring> usb;  // only when a camera has a usb_id; outlives the wrappers in the sources

  struct Source {
    std::unique_ptr<camera::Camera> inner;  // the driver, when `cam` wraps it (USB reset rung)
    std::unique_ptr<camera::Camera> cam;    // only the capture thread calls it (others go through `mailbox`)
    CameraMailbox mailbox;
    std::atomic<std::uint64_t> usb_reopens{0};   // reopens after a USB arrival (capture thread)
    std::atomic<std::uint64_t> usb_removals{0};  // stops after a USB removal (capture thread)
    SyntheticCamera* synthetic = nullptr;
    camera::CameraConfig config;
    std::unique_ptr<FramePool> pool;
    std::unique_ptr<Edge<FrameToken>> out;
    StageRecord* record = nullptr;
  };
  Source colour, range;
  // Fusion waits on both capture rings at once: each capture thread also rings this after its push.
  ipc::WakeSignal fusion_input;

  std::unique_ptr<Edge<PairToken>> pairs;
  std::unique_ptr<FramePool> job_pool;
  std::vector<Job> jobs;
  std::vector<std::unique_ptr<Edge<JobToken>>> to_sift, from_sift;
  std::unique_ptr<Edge<JobToken>> to_broadcast;
  std::optional<net::Sender> sender;
  std::optional<dds::DetectionWriter> dds_out;  // [dds] enabled: every result also on the DDS topic
  std::atomic<std::uint64_t> dds_published{0}, dds_failures{0};
  // [offload] remote: segment -> offload (-> workers over DDS, or on board) -> broadcast.
  // [offload] remote-search: segment -> SIFT -> search stage -> offload (-> searchers over DDS, or on board) ->
  // broadcast.
  std::optional<dds::WorkerLink> offload_link;
  bool offload_descriptors = false;  // remote-search: the search stage, not the segment stage, feeds `to_offload`
  std::unique_ptr<Edge<JobToken>> to_offload, from_offload;
  std::atomic<std::uint32_t> offload_live{0};  // live workers; 0 = the segment stage keeps everything on board
  std::atomic<std::uint64_t> off_sent{0}, off_results{0}, off_resent{0}, off_local{0}, off_duplicates{0},
      off_send_failures{0};

  std::vector<std::unique_ptr<StageRecord>> records;
  StageRecord *fusion_rec = nullptr, *segment_rec = nullptr, *search_rec = nullptr, *broadcast_rec = nullptr;
  StageRecord* offload_rec = nullptr;
  std::vector<StageRecord*> sift_recs;
  std::vector<std::thread> threads;

  std::atomic<std::uint64_t> sequence{0}, segment_drops{0}, results{0};
  sift::SiftCapacity sift_capacity;              // the largest segment a SIFT worker reserves for at start-up
  std::atomic<std::uint64_t> sift_growths{0};    // SIFT jobs that grew a buffer beyond that reservation
  std::atomic<std::uint64_t> sift_too_small{0};  // segments smaller than SIFT's minimum side: no features
  std::size_t job_keypoints = 4096;              // keypoints each job slot (and the searcher) reserves for
  std::atomic<std::uint64_t> pairs_done{0};      // pairs the segment stage finished or a queue dropped
  std::atomic<std::uint64_t> gt_segments{0}, gt_right{0}, gt_objects{0}, gt_objects_right{0};
  PerfCounter latency;  // work = capture -> publish

  StageRecord* add_record(std::string name, bool source) {
    records.push_back(std::make_unique<StageRecord>());
    records.back()->name = std::move(name);
    records.back()->source = source;
    return records.back().get();
  }

  config::RuntimeParams current_params(std::uint32_t& seen) {
    std::lock_guard lock(params_mu);
    seen = params_gen.load(std::memory_order_acquire);
    return params;
  }

  void release_pair(PairToken t) noexcept {
    colour.pool->release(t.colour);
    range.pool->release(t.range);
    pairs_done.fetch_add(1, std::memory_order_release);  // segmented (jobs dispatched) or dropped
  }

  // ---- capture: one thread per camera ----
  void capture_loop(Source& src) {
    setup_thread("cap-" + src.config.name, cfg.threads.capture, rt_warned);
    const Nanos period = static_cast<Nanos>(1e9 / std::max(1.0, src.config.settings.fps));
    const Nanos timeout =
        std::min<Nanos>(std::max<Nanos>(src.config.settings.frame_timeout_ns, 2 * period), 100'000'000);
    const Nanos stall_ns = ms_to_ns(cfg.watchdog.stall_ms);
    const Nanos recover_ns = ms_to_ns(cfg.watchdog.recover_interval_ms);
    Nanos last_frame = monotonic_ns(), last_recover = 0;
    int step = 0;
    log::RateLimit limit(1'000'000'000, 1);
    while (!stopping.load(std::memory_order_relaxed)) {
      // Between frames: requests other threads posted for this camera (parameters, USB arrival).
      src.mailbox.serve(*src.cam);
      const unsigned events = src.mailbox.take_usb_events();
      if (events & CameraMailbox::kLeft) {
        // Let go of the vanished device; an arrival (or the ladder's reopen) brings the camera back.
        (void)src.cam->stop();
        src.usb_removals.fetch_add(1, std::memory_order_relaxed);
        RS_LOG(warning, "camera", "%s: USB device left: camera stopped until it returns", src.config.name.c_str());
      }
      if (events & CameraMailbox::kArrived) {
        auto r = src.cam->recover(camera::RecoveryStep::reopen);
        src.usb_reopens.fetch_add(1, std::memory_order_relaxed);
        if (r) {
          RS_LOG(notice, "camera", "%s: reopened after its USB device arrived", src.config.name.c_str());
          step = 0;
          last_frame = monotonic_ns();
        } else {
          RS_LOG(warning, "camera", "%s: reopen after USB arrival failed: %s", src.config.name.c_str(),
                 r.error().message().c_str());
        }
      }
      const Nanos t0 = monotonic_ns();
      auto frame = src.cam->dequeue(*src.pool, timeout);
      const Nanos t1 = monotonic_ns();
      if (frame) {
        if (step != 0) RS_LOG(notice, "camera", "%s: frames flowing again", src.config.name.c_str());
        step = 0;
        last_frame = t1;
        src.record->perf.record(t0, t1);
        tap->on_frame_buffer(src.config.name, *frame);
        const FrameToken tok{frame->index(), static_cast<std::uint32_t>(frame->meta().frame_id)};
        frame->release();
        if (auto back = src.out->push(tok)) src.pool->release(back->index);
        fusion_input.notify();
        continue;
      }
      if (frame.error().code() == Errc::exhausted) {
        src.record->perf.add_drops(1);
        if (limit.allow()) RS_LOG(warning, "camera", "%s", frame.error().message().c_str());
        continue;
      }
      // No frame: past the stall threshold, climb the recovery ladder one step per interval.
      if (t1 - last_frame >= stall_ns && t1 - last_recover >= recover_ns) {
        last_recover = t1;
        const auto s = static_cast<camera::RecoveryStep>(step % 4);
        auto r = src.cam->recover(s);
        if (r) {
          RS_LOG(notice, "camera", "%s: recovery step '%s' done", src.config.name.c_str(),
                 std::string(camera::to_string(s)).c_str());
        } else if (r.error().code() != Errc::unsupported) {
          RS_LOG(warning, "camera", "%s: recovery step '%s' failed: %s", src.config.name.c_str(),
                 std::string(camera::to_string(s)).c_str(), r.error().message().c_str());
        }
        ++step;
        // An unsupported step costs no time: try the next one at once.
        if (!r && r.error().code() == Errc::unsupported) last_recover = 0;
      }
    }
  }

  // ---- fusion: pairs colour and range frames with the smallest arrival gap ----
  void fusion_loop() {
    setup_thread("fusion", cfg.threads.fusion, rt_warned);
    fusion::Fuser<PooledBuffer> fuser(make_fuser_options(cfg));
    ipc::ArrivalAnticipator input_anticipator(static_cast<Nanos>(cfg.threads.capture.spin_us) * 1000);
    std::uint64_t unpaired_seen = 0;
    while (!stopping.load(std::memory_order_relaxed)) {
      fusion_rec->perf.beat(monotonic_ns());
      // Frames the fuser let go without ever pairing them (e.g. colour frames while the range camera stalls) are
      // this stage's drops: without them a stalled partner would lose frames silently.
      const std::uint64_t unpaired = fuser.stats().colour_unpaired + fuser.stats().range_unpaired;
      if (unpaired != unpaired_seen) {
        fusion_rec->perf.add_drops(unpaired - unpaired_seen);
        unpaired_seen = unpaired;
      }
      auto next = ipc::pop_wait(fusion_input, input_anticipator, kPollNs, 0,
                                [this]() -> std::optional<std::pair<fusion::Stream, FrameToken>> {
                                  if (auto c = colour.out->try_pop()) return std::pair{fusion::Stream::colour, *c};
                                  if (auto r = range.out->try_pop()) return std::pair{fusion::Stream::range, *r};
                                  return std::nullopt;
                                });
      if (!next) continue;
      const auto [stream, tok] = *next;
      Source* src = stream == fusion::Stream::colour ? &colour : &range;
      const Nanos t0 = monotonic_ns();
      // Paired by capture time (each source maps its timestamps to CLOCK_MONOTONIC), not by when we popped them.
      const Nanos t_frame = src->pool->meta(tok.index).t_capture_ns;
      auto pair = fuser.process(stream, PooledBuffer(*src->pool, tok.index), t_frame);
      if (pair) {
        tap->on_pair_buffers(pair->colour, pair->range);
        const PairToken pt{pair->colour.release(), pair->range.release()};
        if (auto back = pairs->push(pt)) release_pair(*back);
      }
      fusion_rec->perf.record(t0, monotonic_ns());
    }
  }

  // ---- segmentation + rescale: one pair in, one job per segment out ----
  void segment_loop() {
    setup_thread("segment", cfg.threads.segment, rt_warned);
    std::uint32_t gen = 0;
    config::RuntimeParams p = current_params(gen);
    segment::Segmenter segmenter(make_segmenter_options(cfg, p), make_calibration(cfg, colour_k, range_k));
    std::optional<segment::Rescaler> rescaler(std::in_place, make_rescale_options(cfg, p, *database));
    cv::Mat scratch;
    std::vector<TapSegment> tap_segments;
    tap_segments.reserve(256);
    std::size_t next_worker = 0;
    log::RateLimit limit(1'000'000'000, 1);
    while (!stopping.load(std::memory_order_relaxed)) {
      segment_rec->perf.beat(monotonic_ns());
      if (params_gen.load(std::memory_order_acquire) != gen) {
        p = current_params(gen);
        (void)segmenter.set_options(make_segmenter_options(cfg, p));  // validated by apply()
        rescaler.emplace(make_rescale_options(cfg, p, *database));
      }
      auto tok = pairs->pop_wait(kPollNs);
      if (!tok) continue;
      const Nanos t0 = monotonic_ns();
      const FrameMeta& cm = colour.pool->meta(tok->colour);
      const FrameMeta& rm = range.pool->meta(tok->range);
      const cv::Mat colour_img(cm.height, cm.width, CV_8UC3, colour.pool->data(tok->colour).data(),
                               static_cast<std::size_t>(cm.stride));
      const cv::Mat range_img(rm.height, rm.width, CV_16UC1, range.pool->data(tok->range).data(),
                              static_cast<std::size_t>(rm.stride));
      const segment::RangeInput in{range_img, rm.range_unit_mm, rm.range_invalid_high};
      auto segs = segmenter.process(colour_img.size(), in, cm.frame_id, cm.t_capture_ns, rm.t_capture_ns);
      if (!segs) {
        if (limit.allow())
          RS_LOG(warning, "segment", "frame %llu: %s", static_cast<unsigned long long>(cm.frame_id),
                 segs.error().message().c_str());
        release_pair(*tok);
        segment_rec->perf.record(t0, monotonic_ns());
        continue;
      }
      tap_segments.clear();
      for (const segment::Segment& seg : *segs) {
        if (tap_segments.size() < tap_segments.capacity()) {
          tap_segments.push_back(TapSegment{seg.sid, seg.frame_id, seg.box_colour.x, seg.box_colour.y,
                                            seg.box_colour.width, seg.box_colour.height, seg.median_range_mm, seg.bin});
        }
        dispatch(seg, colour_img, cm, *rescaler, scratch, next_worker, limit);
      }
      tap->on_segments(tap_segments);
      release_pair(*tok);
      segment_rec->perf.record(t0, monotonic_ns());
    }
  }

  void dispatch(const segment::Segment& seg, const cv::Mat& colour_img, const FrameMeta& cm,
                segment::Rescaler& rescaler, cv::Mat& scratch, std::size_t& next_worker, log::RateLimit& limit) {
    auto slot = job_pool->acquire();
    if (!slot) {
      segment_drops.fetch_add(1, std::memory_order_relaxed);
      segment_rec->perf.add_drops(1);
      return;
    }
    Job& job = jobs[*slot];
    job.sid = seg.sid;
    job.frame_id = cm.frame_id;
    job.box = seg.box_colour;
    job.range_mm = seg.median_range_mm;
    job.t_capture_ns = cm.t_capture_ns;
    job.flags = 0;
    job.scale = 1;
    job.remote = false;
    FrameMeta& jm = job_pool->meta(*slot);
    const std::size_t capacity = job_pool->buffer_bytes();
    cv::Mat grey_src;
    if (cfg.rescale.enabled) {
      // A segment too small once rescaled is an expected refusal (far or partly hidden objects): checked here with
      // the rescaler's rounding, so that no error message is built (allocated) for it on the frame path.
      const cv::Rect cut = seg.box_colour & cv::Rect(0, 0, colour_img.cols, colour_img.rows);
      const double s = rescaler.scale_for(seg.median_range_mm);
      const int min_side = rescaler.options().min_side_px;
      if (std::isfinite(s) && cut.area() > 0 &&
          (std::max(1L, std::lround(cut.width * s)) < min_side ||
           std::max(1L, std::lround(cut.height * s)) < min_side)) {
        if (limit.allow())
          RS_LOG(warning, "segment", "sid %llu: rescaled below min_side_px %d, refused",
                 static_cast<unsigned long long>(job.sid), min_side);
        job_pool->release(*slot);
        return;
      }
      auto r = rescaler.process(colour_img, seg, scratch);
      if (!r) {
        if (limit.allow())
          RS_LOG(warning, "segment", "sid %llu: %s", static_cast<unsigned long long>(job.sid),
                 r.error().message().c_str());
        job_pool->release(*slot);
        return;
      }
      job.scale = r->scale;
      job.flags |= net::kRescaled | (r->scale > 1.f ? net::kUpscaled : 0u);
      grey_src = r->image;
    }
    const cv::Rect box = seg.box_colour & cv::Rect(0, 0, colour_img.cols, colour_img.rows);
    const cv::Size size = grey_src.empty() ? box.size() : grey_src.size();
    if (size.area() <= 0 || static_cast<std::size_t>(size.area()) > capacity) {
      job_pool->release(*slot);
      segment_drops.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    jm.width = size.width;
    jm.height = size.height;
    jm.stride = size.width;
    jm.format = PixelFormat::grey8;
    jm.frame_id = cm.frame_id;
    cv::Mat dst(size, CV_8UC1, job_pool->data(*slot).data(), static_cast<std::size_t>(jm.stride));
    if (grey_src.empty()) {
      segment::AreaShrink::bgr_to_grey(colour_img(box), dst);  // cv::cvtColor's pixels, no thread-pool allocation
    } else if (grey_src.type() == CV_8UC1) {
      grey_src.copyTo(dst);
    } else {
      cv::cvtColor(grey_src, dst, cv::COLOR_BGR2GRAY);
    }
    // [offload] remote with a live worker: to the offload stage, unless its (small) queue is full because every
    // worker has its fill of segments in flight; then, as with no worker at all, on board.
    if (to_offload && !offload_descriptors && offload_live.load(std::memory_order_relaxed) > 0 &&
        !to_offload->push(*slot))
      return;
    // Round-robin over the workers; a full lossless ring passes the job to the next one.
    for (std::size_t tries = 0; tries < to_sift.size(); ++tries) {
      auto& edge = *to_sift[next_worker];
      next_worker = (next_worker + 1) % to_sift.size();
      auto back = edge.push(*slot);
      if (!back) return;
      if (*back != *slot) {  // freshest ring evicted an older job
        job_pool->release(*back);
        segment_drops.fetch_add(1, std::memory_order_relaxed);
        return;
      }
    }
    job_pool->release(*slot);
    segment_drops.fetch_add(1, std::memory_order_relaxed);
  }

  // ---- SIFT workers ----
  // A job's segment into its features. A segment too small for SIFT (a thin box, not rescaled) gets none and is
  // counted: the Sifter would refuse it with a message built on the heap, on the frame path.
  void sift_job(sift::Sifter& sifter, JobToken slot) {
    Job& job = jobs[slot];
    const FrameMeta& jm = job_pool->meta(slot);
    job.features.clear();
    if (!sift::large_enough(jm.width, jm.height)) {
      sift_too_small.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const cv::Mat img(jm.height, jm.width, CV_8UC1, job_pool->data(slot).data(), static_cast<std::size_t>(jm.stride));
    if (!sifter.process(img, job.features)) job.features.clear();
    if (cfg.sift.max_keypoints > 0 && job.features.size() >= static_cast<std::size_t>(cfg.sift.max_keypoints)) {
      job.flags |= net::kKeypointsCapped;
    }
  }

  void sift_loop(std::size_t w) {
    setup_thread("sift-" + std::to_string(w), cfg.threads.sift, rt_warned, static_cast<int>(w));
    std::uint32_t gen = 0;
    config::RuntimeParams p = current_params(gen);
    sift::Sifter sifter(make_sift_options(cfg, p));
    const std::size_t reserved = sifter.reserve(sift_capacity);
    RS_LOG(info, "sift", "sift-%zu: %.1f MB reserved for segments up to %dx%d px (%zu px)", w,
           static_cast<double>(reserved) / 1e6, sift_capacity.max_width, sift_capacity.max_height,
           sift_capacity.max_pixels);
    StageRecord& rec = *sift_recs[w];
    log::RateLimit limit(1'000'000'000, 1);
    while (!stopping.load(std::memory_order_relaxed)) {
      rec.perf.beat(monotonic_ns());
      if (params_gen.load(std::memory_order_acquire) != gen) {
        p = current_params(gen);
        (void)sifter.set_options(make_sift_options(cfg, p));
      }
      auto tok = to_sift[w]->pop_wait(kPollNs);
      if (!tok) continue;
      const Nanos t0 = monotonic_ns();
      Job& job = jobs[*tok];
      const FrameMeta& jm = job_pool->meta(*tok);
      const std::uint64_t growths = sifter.growths();
      const std::size_t kp_capacity = job.features.keypoints.capacity();
      sift_job(sifter, *tok);
      if (sifter.growths() != growths || job.features.keypoints.capacity() != kp_capacity) {
        // Beyond the start-up reservation (an upscaled segment taller than the colour frame, or more keypoints
        // than reserved): this buffer has grown once, later jobs of this size reuse it.
        sift_growths.fetch_add(1, std::memory_order_relaxed);
        if (limit.allow()) {
          RS_LOG(warning, "sift", "sift-%zu: a %dx%d segment with %zu keypoints outgrew the start-up reservation", w,
                 jm.width, jm.height, job.features.size());
        }
      }
      if (auto back = from_sift[w]->push_patiently(*tok, kLosslessWaitNs, [&] {
            rec.perf.beat(monotonic_ns());
            return !stopping.load(std::memory_order_relaxed);
          })) {
        job_pool->release(*back);
        segment_drops.fetch_add(1, std::memory_order_relaxed);
        rec.perf.add_drops(1);
      }
      rec.perf.record(t0, monotonic_ns());
    }
  }

  // The Searcher's answer into the job: the search stage's, and the offload stage's when it works on board.
  void search_job(search::Searcher& searcher, Job& job) const {
    if (auto rec = searcher.process(job.features)) {
      job.object_id = rec->object_id;
      job.runner_up_id = rec->runner_up_id;
      job.votes = rec->votes;
      job.runner_up_votes = rec->runner_up_votes;
      if (rec->object_id >= 0) job.flags |= net::kRecognised;
      if (cfg.search.verify_geometry) job.flags |= net::kGeometryChecked;
    } else {
      job.object_id = job.runner_up_id = -1;
      job.votes = job.runner_up_votes = 0;
    }
  }

  // ---- search: nearest neighbours in the database, votes per object ----
  void search_loop() {
    setup_thread("search", cfg.threads.search, rt_warned);
    std::uint32_t gen = 0;
    config::RuntimeParams p = current_params(gen);
    std::optional<search::Searcher> searcher(std::in_place, *database, make_search_options(cfg, p));
    searcher->reserve(job_keypoints);  // the most a job slot holds without growing
    std::size_t next = 0;
    while (!stopping.load(std::memory_order_relaxed)) {
      search_rec->perf.beat(monotonic_ns());
      if (params_gen.load(std::memory_order_acquire) != gen) {
        p = current_params(gen);
        (void)searcher->set_options(make_search_options(cfg, p));  // validated by apply()
      }
      std::optional<JobToken> tok;
      for (std::size_t i = 0; i < from_sift.size() && !tok; ++i) {
        tok = from_sift[next]->try_pop();
        next = (next + 1) % from_sift.size();
      }
      if (!tok) tok = from_sift[next]->pop_wait(kPollNs / static_cast<Nanos>(from_sift.size()));
      if (!tok) continue;
      const Nanos t0 = monotonic_ns();
      // [offload] remote-search with a live searcher: the descriptors to the offload stage, unless its (small) queue
      // is full because every searcher has its fill in flight; then, as with no searcher at all, searched here.
      if (offload_descriptors && offload_live.load(std::memory_order_relaxed) > 0 && !to_offload->push(*tok)) {
        search_rec->perf.record(t0, monotonic_ns());
        continue;
      }
      Job& job = jobs[*tok];
      search_job(*searcher, job);
      if (auto back = to_broadcast->push_patiently(*tok, kLosslessWaitNs, [&] {
            search_rec->perf.beat(monotonic_ns());
            return !stopping.load(std::memory_order_relaxed);
          })) {
        job_pool->release(*back);
        segment_drops.fetch_add(1, std::memory_order_relaxed);
        search_rec->perf.add_drops(1);
      }
      search_rec->perf.record(t0, monotonic_ns());
    }
  }

  // ---- offload ([offload] remote, remote-search): segments (or their descriptors) to the least-loaded live
  // worker (or searcher), answers back to broadcast ----
  // The table of workers and segments in flight is this thread's alone. A worker that loses liveliness, or lets a
  // segment pass the deadline, has its segments re-sent once to another worker, else done here on board. An answer
  // for a segment no longer in flight (answered already) is dropped: a SID reaches the broadcast stage once. In
  // remote-search the job arrives with its features (SIFT ran on board) and "on board" is the search alone.
  void offload_loop() {
    setup_thread("offload", cfg.threads.search, rt_warned);
    std::uint32_t gen = 0;
    config::RuntimeParams p = current_params(gen);
    std::optional<sift::Sifter> sifter;  // remote only: remote-search jobs have their features already
    if (!offload_descriptors) {
      sifter.emplace(make_sift_options(cfg, p));
      (void)sifter->reserve(sift_capacity);
    }
    search::Searcher searcher(*database, make_search_options(cfg, p));
    searcher.reserve(job_keypoints);
    std::vector<InFlight> flights;
    flights.reserve(jobs.size());
    std::vector<RemoteWorker> workers;
    workers.reserve(64);
    std::vector<std::uint64_t> live;
    live.reserve(64);
    std::vector<dds::Detection> answers;
    answers.reserve(256);
    dds::SegmentSample out;
    dds::DescriptorSample out_desc;
    if (offload_descriptors) {
      out_desc.descriptors.reserve(job_keypoints * sift::kDescriptorBytes);  // as much as a job slot holds
      out_desc.xy.reserve(job_keypoints * 2);
    } else {
      out.pixels.reserve(job_pool->buffer_bytes());
    }
    const Nanos deadline = static_cast<Nanos>(cfg.offload.deadline_ms) * 1'000'000;
    const int max_in_flight = cfg.offload.max_in_flight;
    log::RateLimit limit(1'000'000'000, 1);
    Nanos next_refresh = 0;

    auto find_worker = [&](std::uint64_t id) -> RemoteWorker* {
      for (auto& w : workers)
        if (w.id == id) return &w;
      return nullptr;
    };
    auto finish = [&](JobToken slot) {
      if (auto back = from_offload->push_patiently(slot, kLosslessWaitNs, [&] {
            offload_rec->perf.beat(monotonic_ns());
            return !stopping.load(std::memory_order_relaxed);
          })) {
        job_pool->release(*back);
        segment_drops.fetch_add(1, std::memory_order_relaxed);
        offload_rec->perf.add_drops(1);
      }
    };
    auto on_board = [&](JobToken slot) {
      Job& job = jobs[slot];
      if (sifter) sift_job(*sifter, slot);
      search_job(searcher, job);
      off_local.fetch_add(1, std::memory_order_relaxed);
      finish(slot);
    };
    // To the least-loaded worker with room (not `exclude`, not shunned), else on board.
    auto send = [&](JobToken slot, std::uint64_t exclude, int attempts, Nanos now) {
      RemoteWorker* best = nullptr;
      for (auto& w : workers) {
        if (w.id == exclude || w.shunned_until > now || w.in_flight >= max_in_flight) continue;
        if (best == nullptr || w.in_flight < best->in_flight) best = &w;
      }
      if (best == nullptr || attempts >= 2) return on_board(slot);
      const Job& job = jobs[slot];
      Status st;
      if (offload_descriptors) {
        copy_segment_fields(job, out_desc);
        const std::size_t n = job.features.size();
        out_desc.count = static_cast<std::uint32_t>(n);
        // Within the reserved capacity unless SIFT outgrew the job's reservation too (counted as sift_growths).
        out_desc.descriptors.assign(job.features.descriptors.begin(), job.features.descriptors.end());
        out_desc.xy.resize(2 * n);
        for (std::size_t k = 0; k < n; ++k) {
          out_desc.xy[2 * k] = job.features.keypoints[k].x;
          out_desc.xy[2 * k + 1] = job.features.keypoints[k].y;
        }
        out_desc.worker = best->id;
        st = offload_link->send(out_desc);
      } else {
        const FrameMeta& jm = job_pool->meta(slot);
        copy_segment_fields(job, out);
        out.width = static_cast<std::uint32_t>(jm.width);
        out.height = static_cast<std::uint32_t>(jm.height);
        const std::size_t n = static_cast<std::size_t>(jm.width) * static_cast<std::size_t>(jm.height);
        out.pixels.resize(n);  // within the reserved capacity
        std::memcpy(out.pixels.data(), job_pool->data(slot).data(), n);
        out.worker = best->id;
        st = offload_link->send(out);
      }
      if (!st) {
        off_send_failures.fetch_add(1, std::memory_order_relaxed);
        if (limit.allow()) RS_LOG(warning, "offload", "%s: on board", st.error().message().c_str());
        return on_board(slot);
      }
      ++best->in_flight;
      flights.push_back(InFlight{slot, job.sid, best->id, now, attempts + 1});
      off_sent.fetch_add(1, std::memory_order_relaxed);
      if (attempts > 0) off_resent.fetch_add(1, std::memory_order_relaxed);
    };
    // Takes flight i out of the table and sends it again (not to the worker that failed it).
    auto resend = [&](std::size_t i, Nanos now) {
      const InFlight f = flights[i];
      flights[i] = flights.back();
      flights.pop_back();
      if (RemoteWorker* w = find_worker(f.worker)) --w->in_flight;
      send(f.slot, f.worker, f.attempts, now);
    };

    while (!stopping.load(std::memory_order_relaxed)) {
      offload_rec->perf.beat(monotonic_ns());
      if (params_gen.load(std::memory_order_acquire) != gen) {
        p = current_params(gen);
        if (sifter) (void)sifter->set_options(make_sift_options(cfg, p));
        (void)searcher.set_options(make_search_options(cfg, p));
      }
      Nanos now = monotonic_ns();
      if (now >= next_refresh) {
        next_refresh = now + kWorkerRefreshNs;
        offload_link->live_workers(live);
        for (std::size_t i = 0; i < workers.size();) {
          if (std::find(live.begin(), live.end(), workers[i].id) != live.end()) {
            ++i;
            continue;
          }
          RS_LOG(warning, "offload", "worker %016llx lost (liveliness): its %d segment(s) re-sent",
                 static_cast<unsigned long long>(workers[i].id), workers[i].in_flight);
          const std::uint64_t gone = workers[i].id;
          workers[i] = workers.back();
          workers.pop_back();
          for (std::size_t k = 0; k < flights.size();) {
            if (flights[k].worker == gone) {
              resend(k, now);
            } else {
              ++k;
            }
          }
        }
        for (const std::uint64_t id : live) {
          if (find_worker(id) == nullptr && workers.size() < workers.capacity()) {
            workers.push_back(RemoteWorker{id, 0, 0});
            RS_LOG(info, "offload", "worker %016llx live", static_cast<unsigned long long>(id));
          }
        }
        offload_live.store(static_cast<std::uint32_t>(workers.size()), std::memory_order_relaxed);
      }
      // New segments while a worker has room (else they wait in the queue, and the segment stage keeps the next
      // ones on board); with no worker left, what is still queued is done here.
      bool room = false;
      for (const auto& w : workers) room |= w.shunned_until <= now && w.in_flight < max_in_flight;
      answers.clear();
      if (room || workers.empty()) {
        if (auto tok = to_offload->pop_wait(kOffloadWaitNs)) {
          const Nanos t0 = monotonic_ns();
          send(*tok, 0, 0, t0);
          offload_rec->perf.record(t0, monotonic_ns());
        }
        (void)offload_link->take(answers, 0);
      } else {
        (void)offload_link->take(answers, kOffloadWaitNs);
      }
      now = monotonic_ns();
      for (const dds::Detection& answer : answers) {
        const net::ResultDatagram& a = answer.result;
        auto it = std::find_if(flights.begin(), flights.end(), [&](const InFlight& f) { return f.sid == a.sid; });
        if (it == flights.end()) {
          off_duplicates.fetch_add(1, std::memory_order_relaxed);  // answered already (re-sent, or late)
          continue;
        }
        Job& job = jobs[it->slot];
        job.object_id = a.object_id;
        job.runner_up_id = a.runner_up_id;
        job.votes = a.votes;
        job.runner_up_votes = a.runner_up_votes;
        job.remote = true;
        job.remote_descriptors = a.descriptors;
        job.remote_name.assign(answer.object_name);
        job.flags |= a.flags & net::kRecognised;
        if (cfg.search.verify_geometry) job.flags |= net::kGeometryChecked;
        if (cfg.sift.max_keypoints > 0 && a.descriptors >= static_cast<std::uint32_t>(cfg.sift.max_keypoints))
          job.flags |= net::kKeypointsCapped;
        if (RemoteWorker* w = find_worker(it->worker)) --w->in_flight;
        const JobToken slot = it->slot;
        *it = flights.back();
        flights.pop_back();
        off_results.fetch_add(1, std::memory_order_relaxed);
        finish(slot);
      }
      for (std::size_t i = 0; i < flights.size();) {
        if (now - flights[i].sent_ns <= deadline) {
          ++i;
          continue;
        }
        if (RemoteWorker* w = find_worker(flights[i].worker)) {
          w->shunned_until = now + deadline;
          if (limit.allow())
            RS_LOG(warning, "offload", "worker %016llx missed the %d ms deadline: shunned for as long",
                   static_cast<unsigned long long>(w->id), cfg.offload.deadline_ms);
        }
        resend(i, now);
      }
    }
    for (const InFlight& f : flights) job_pool->release(f.slot);  // stopping: unanswered segments back to the pool
  }

  // ---- broadcast: one datagram per segment ----
  void broadcast_loop() {
    setup_thread("broadcast", cfg.threads.broadcast, rt_warned);
    std::array<std::uint8_t, net::kDatagramBytes> bytes{};
    std::uint64_t drops_seen = 0;
    log::RateLimit dds_limit(1'000'000'000, 1);
    while (!stopping.load(std::memory_order_relaxed)) {
      broadcast_rec->perf.beat(monotonic_ns());
      std::optional<JobToken> tok = to_broadcast->try_pop();
      if (!tok && from_offload) tok = from_offload->try_pop();
      if (!tok) tok = to_broadcast->pop_wait(from_offload ? kOffloadWaitNs : kPollNs);
      if (!tok) continue;
      const Nanos t0 = monotonic_ns();
      const Job& job = jobs[*tok];
      net::ResultDatagram d;
      d.sequence = sequence.fetch_add(1, std::memory_order_relaxed);
      copy_segment_fields(job, d);
      d.object_id = job.object_id;
      d.runner_up_id = job.runner_up_id;
      d.votes = job.votes;
      d.runner_up_votes = job.runner_up_votes;
      d.descriptors = job.remote ? job.remote_descriptors : static_cast<std::uint32_t>(job.features.size());
      const std::uint64_t drops_now = total_drops();
      if (drops_now != drops_seen) d.flags |= net::kQueueDropsBefore;
      drops_seen = drops_now;
      d.t_publish_ns = monotonic_ns();
      net::encode(d, bytes);
      sender->send(bytes);
      if (dds_out) publish_dds(d, job, dds_limit);
      results.fetch_add(1, std::memory_order_relaxed);
      latency.record(d.t_capture_ns, d.t_publish_ns);
      if (scene) score(job, d);
      tap->on_result(d);
      job_pool->release(*tok);
      broadcast_rec->perf.record(t0, monotonic_ns());
    }
  }

  // The same result on the DDS topic; a failure is counted and logged, never stops the UDP output.
  void publish_dds(const net::ResultDatagram& d, const Job& job, log::RateLimit& limit) {
    std::string_view name = d.object_id >= 0 ? database->object_name(d.object_id) : std::string_view();
    if (name.empty() && job.remote) name = job.remote_name;  // an object only the remote database holds
    if (auto st = dds_out->publish(d, name); st) {
      dds_published.fetch_add(1, std::memory_order_relaxed);
    } else {
      dds_failures.fetch_add(1, std::memory_order_relaxed);
      if (limit.allow()) RS_LOG(warning, "dds", "%s", st.error().message().c_str());
    }
  }

  // Compares a result with what the synthetic scene really showed.
  void score(const Job& job, const net::ResultDatagram& d) noexcept {
    const int truth = scene->ground_truth(job.t_capture_ns, colour_k, job.box);
    std::string_view truth_name = truth >= 0 ? std::string_view(scene->name(static_cast<std::size_t>(truth))) : "";
    std::string_view got = d.object_id >= 0 ? database->object_name(d.object_id) : "";
    const bool right = truth_name == got;
    gt_segments.fetch_add(1, std::memory_order_relaxed);
    if (right) gt_right.fetch_add(1, std::memory_order_relaxed);
    if (truth >= 0) {
      gt_objects.fetch_add(1, std::memory_order_relaxed);
      if (right) gt_objects_right.fetch_add(1, std::memory_order_relaxed);
    }
  }

  std::uint64_t total_drops() const noexcept {
    std::uint64_t n = segment_drops.load(std::memory_order_relaxed);
    for (auto& r : records) {
      if (r->queue_drops) n += r->queue_drops();
    }
    return n;
  }
};

namespace {

// A camera with a usb_id: behind the USB reset rung, and watched for hotplug (see usb_wiring.hpp).
Status wire_usb(Pipeline::Impl& m, Pipeline::Impl::Source& src) {
  auto match = usb_match_of(src.config);
  if (!match) return std::unexpected(match.error());
  if (!*match) return {};
  if (!m.usb) {
    auto usb = UsbWiring::create();
    if (!usb) return std::unexpected(usb.error().context("camera \"" + src.config.name + "\": usb_id"));
    m.usb = std::move(*usb);
  }
  src.inner = std::move(src.cam);
  src.cam = m.usb->wrap(*src.inner, **match);
  if (auto st = m.usb->watch(**match, src.mailbox, src.config.name); !st) {
    RS_LOG(warning, "camera", "%s: no USB hotplug (%s): a replugged camera comes back through the recovery ladder",
           src.config.name.c_str(), st.error().message().c_str());
  }
  RS_LOG(info, "camera", "%s: USB %s: port reset is the last recovery step", src.config.name.c_str(),
         (*match)->to_string().c_str());
  return {};
}

}  // namespace

Pipeline::Pipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Pipeline::~Pipeline() { stop(); }

Result<std::unique_ptr<Pipeline>> Pipeline::create(const config::Config& cfg, Tap* tap) {
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.cfg = cfg;
  if (tap != nullptr) m.tap = tap;
  m.params = config::runtime_params(cfg);

  auto dbr = db::Database::open(cfg.search.database);
  if (!dbr) return std::unexpected(dbr.error().context("search.database"));
  m.database.emplace(std::move(*dbr));
  if (m.database->object_count() == 0) {
    return fail(Errc::bad_input, "search.database " + cfg.search.database + ": holds no objects");
  }

  // Sources.
  bool synthetic = false;
  for (const auto& cc : cfg.cameras) synthetic |= cc.driver == camera::Driver::synthetic;
  if (synthetic) {
    auto scene = Scene::load(cfg.scene, monotonic_ns());
    if (!scene) return std::unexpected(scene.error());
    m.scene = *scene;
  }
  for (const auto& cc : cfg.cameras) {
    Impl::Source& src = cc.role == camera::Role::colour ? m.colour : m.range;
    src.config = cc;
    std::size_t bytes = 0;
    if (cc.driver == camera::Driver::synthetic) {
      auto cam = std::make_unique<SyntheticCamera>(cc, m.scene);
      src.synthetic = cam.get();
      bytes = cam->frame_bytes();
      (cc.role == camera::Role::colour ? m.colour_k : m.range_k) = cam->intrinsics();
      src.cam = std::move(cam);
    } else {
      auto cam = make_camera(cc, static_cast<std::uint32_t>(&cc - cfg.cameras.data()), m.playback);
      if (!cam) return std::unexpected(cam.error().context("camera \"" + cc.name + "\""));
      src.cam = std::move(*cam);
      const int bpp = bytes_per_pixel(cc.settings.format);
      bytes = static_cast<std::size_t>(std::max(1, cc.settings.width)) * std::max(1, cc.settings.height) * bpp;
    }
    if (auto st = wire_usb(m, src); !st) return std::unexpected(st.error());
    // Every place a frame can wait: its ring, the fuser's history, the pair ring, the segment stage, capture, the
    // fused tap's thread; + 2 for the raw tap's thread (one of this camera's frames pending, one being copied).
    const auto count =
        static_cast<std::uint32_t>(2 * cfg.threads.capture.queue_depth + 2 * cfg.threads.fusion.queue_depth + 10);
    src.pool = std::make_unique<FramePool>(cc.name, count, bytes);
    src.out = std::make_unique<Edge<FrameToken>>(cfg.threads.capture);
    src.record = m.add_record(cc.name, true);
  }
  // Hardware cameras (also next to a synthetic one): a pinhole from the configured size.
  if (m.colour.synthetic == nullptr)
    m.colour_k = Intrinsics::from_hfov(m.colour.config.settings.width, m.colour.config.settings.height, 60);
  if (m.range.synthetic == nullptr)
    m.range_k = Intrinsics::from_hfov(m.range.config.settings.width, m.range.config.settings.height, 60);

  const auto& t = cfg.threads;
  m.pairs = std::make_unique<Edge<PairToken>>(t.fusion);
  const int colour_px = std::max(1, m.colour.config.settings.width) * std::max(1, m.colour.config.settings.height);
  const int job_px = cfg.daemon.max_segment_px > 0 ? cfg.daemon.max_segment_px : colour_px;
  m.job_pool = std::make_unique<FramePool>("segments", static_cast<std::uint32_t>(cfg.daemon.segment_pool),
                                           static_cast<std::size_t>(job_px));
  m.jobs.resize(static_cast<std::size_t>(cfg.daemon.segment_pool));
  // As-fast-as-possible playback replays losslessly: a new pair once the earlier ones are through (no job left).
  m.playback.set_pacing([&m](std::uint64_t pairs) {
    return m.pairs_done.load(std::memory_order_acquire) >= pairs && m.job_pool->available() == m.job_pool->capacity();
  });
  // The largest SIFT job: a segment fits its job slot (job_px bytes) and is at most as tall as the colour frame (cut
  // from it, or shrunk; an upscaled one may be taller and then grows the worker's buffers once, counted). Each worker
  // reserves for it at start-up: ~140 bytes per job_px pixel with first_octave = -1 (42.8 MB per worker for
  // 640x480), about a third of that with first_octave = 0; daemon.max_segment_px caps it (rangesift.toml). Mapped,
  // touched only by segments that large.
  m.sift_capacity.max_height = std::max(1, m.colour.config.settings.height);
  m.sift_capacity.max_width = std::max(1, m.colour.config.settings.width);
  if (cfg.rescale.enabled && cfg.rescale.allow_upscale) {
    m.sift_capacity.max_width = std::max(m.sift_capacity.max_width, job_px / std::max(1, cfg.rescale.min_side_px));
  }
  m.sift_capacity.max_pixels = static_cast<std::size_t>(job_px);
  // Keypoints per job: max_keypoints bounds them; unlimited reserves 4096 (~600 KB per slot), a segment with more
  // grows its slot once (counted in sift_growths).
  m.job_keypoints = cfg.sift.max_keypoints > 0
                        ? std::min(static_cast<std::size_t>(cfg.sift.max_keypoints),
                                   static_cast<std::size_t>(job_px) / sift::kPixelsPerCandidate * 2)
                        : std::size_t{4096};
  for (auto& j : m.jobs) {  // sized once so the frame path does not grow them
    reserve_resident(j.features.keypoints, m.job_keypoints);
    reserve_resident(j.features.descriptors, m.job_keypoints * sift::kDescriptorBytes);
    j.remote_name.reserve(256);
  }
  for (int w = 0; w < t.sift_workers; ++w) {
    m.to_sift.push_back(std::make_unique<Edge<JobToken>>(t.segment));
    m.from_sift.push_back(std::make_unique<Edge<JobToken>>(t.sift));
  }
  m.to_broadcast = std::make_unique<Edge<JobToken>>(t.search);

  auto sender = net::Sender::open(make_endpoint(cfg));
  if (!sender) return std::unexpected(sender.error().context("output"));
  m.sender.emplace(std::move(*sender));
  const bool remote = cfg.offload.mode != config::OffloadMode::local;
  const bool remote_search = cfg.offload.mode == config::OffloadMode::remote_search;
  std::shared_ptr<dds::Participant> participant;  // one per process and domain: results and offload share it
  if (cfg.dds.enabled || remote) {
    auto p = dds::Participant::open(cfg.dds);
    if (!p) return std::unexpected(p.error().context(remote ? "offload" : "dds"));
    participant = std::move(*p);
  }
  if (cfg.dds.enabled) {
    auto writer = dds::DetectionWriter::open(participant, cfg.dds.topic);
    if (!writer) return std::unexpected(writer.error().context("dds"));
    m.dds_out.emplace(std::move(*writer));
    RS_LOG(info, "dds", "publishing results on \"%s\" (domain %d)", cfg.dds.topic.c_str(), cfg.dds.domain_id);
  }
  if (remote) {
    auto link = dds::WorkerLink::open(participant, remote_search ? dds::WorkerRole::searcher : dds::WorkerRole::sifter);
    if (!link) return std::unexpected(link.error().context("offload"));
    m.offload_link.emplace(std::move(*link));
    m.offload_descriptors = remote_search;
    // Lossless and short: a full queue means every worker has its fill in flight, and the segment stage (the search
    // stage in remote-search) then keeps the segment on board instead of waiting.
    config::ThreadSpec spec = remote_search ? t.sift : t.segment;
    spec.queue_kind = config::QueueKind::lossless;
    spec.queue_depth = 2;
    m.to_offload = std::make_unique<Edge<JobToken>>(spec);
    spec = t.search;
    spec.queue_kind = config::QueueKind::lossless;
    m.from_offload = std::make_unique<Edge<JobToken>>(spec);
    RS_LOG(info, "offload", "%s (domain %d, deadline %d ms, %d in flight per worker)",
           remote_search ? "SIFT on board, search on remote searchers" : "SIFT + search on remote workers",
           cfg.dds.domain_id, cfg.offload.deadline_ms, cfg.offload.max_in_flight);
  }

  // Stage records and their input edges.
  for (Impl::Source* s : {&m.colour, &m.range}) (void)s;
  m.fusion_rec = m.add_record("fusion", false);
  m.fusion_rec->queue_size = [&m] { return m.colour.out->size() + m.range.out->size(); };
  m.fusion_rec->queue_capacity = m.colour.out->capacity() + m.range.out->capacity();
  m.fusion_rec->queue_drops = [&m] { return m.colour.out->drops() + m.range.out->drops(); };
  m.segment_rec = m.add_record("segment", false);
  m.segment_rec->queue_size = [&m] { return m.pairs->size(); };
  m.segment_rec->queue_capacity = m.pairs->capacity();
  m.segment_rec->queue_drops = [&m] { return m.pairs->drops(); };
  for (std::size_t w = 0; w < m.to_sift.size(); ++w) {
    auto* r = m.add_record("sift-" + std::to_string(w), false);
    Edge<JobToken>* e = m.to_sift[w].get();
    r->queue_size = [e] { return e->size(); };
    r->queue_capacity = e->capacity();
    r->queue_drops = [e] { return e->drops(); };
    m.sift_recs.push_back(r);
  }
  m.search_rec = m.add_record("search", false);
  m.search_rec->queue_size = [&m] {
    std::size_t n = 0;
    for (auto& e : m.from_sift) n += e->size();
    return n;
  };
  for (auto& e : m.from_sift) m.search_rec->queue_capacity += e->capacity();
  m.search_rec->queue_drops = [&m] {
    std::uint64_t n = 0;
    for (auto& e : m.from_sift) n += e->drops();
    return n;
  };
  if (m.to_offload) {
    // Its queue's refusals are not drops (the segment stays on board), so no queue_drops.
    m.offload_rec = m.add_record("offload", false);
    m.offload_rec->queue_size = [&m] { return m.to_offload->size(); };
    m.offload_rec->queue_capacity = m.to_offload->capacity();
  }
  m.broadcast_rec = m.add_record("broadcast", false);
  m.broadcast_rec->queue_size = [&m] { return m.to_broadcast->size(); };
  m.broadcast_rec->queue_capacity = m.to_broadcast->capacity();
  m.broadcast_rec->queue_drops = [&m] { return m.to_broadcast->drops(); };

  // Validate the stage options once here, so a bad value fails start-up instead of a stage thread.
  if (auto st = validate_stage_options(cfg, m.params, *m.database, m.colour_k, m.range_k); !st) {
    return std::unexpected(st.error());
  }
  return std::unique_ptr<Pipeline>(new Pipeline(std::move(impl)));
}

Status Pipeline::start() {
  Impl& m = *impl_;
  if (m.cfg.daemon.lock_memory) {
    if (auto st = lock_all_memory(); !st)
      RS_LOG(warning, "daemon", "mlockall refused: %s", st.error().message().c_str());
  }
  for (Impl::Source* src : {&m.colour, &m.range}) {
    if (auto st = src->cam->open(); !st)
      return std::unexpected(st.error().context("camera \"" + src->config.name + "\""));
    if (auto st = src->cam->configure(src->config.settings); !st) {
      return std::unexpected(st.error().context("camera \"" + src->config.name + "\""));
    }
    if (auto st = src->cam->start(); !st)
      return std::unexpected(st.error().context("camera \"" + src->config.name + "\""));
  }
  m.threads.emplace_back([&m] { m.broadcast_loop(); });
  m.threads.emplace_back([&m] { m.search_loop(); });
  if (m.to_offload) m.threads.emplace_back([&m] { m.offload_loop(); });
  for (std::size_t w = 0; w < m.to_sift.size(); ++w) m.threads.emplace_back([&m, w] { m.sift_loop(w); });
  m.threads.emplace_back([&m] { m.segment_loop(); });
  m.threads.emplace_back([&m] { m.fusion_loop(); });
  m.threads.emplace_back([&m] { m.capture_loop(m.colour); });
  m.threads.emplace_back([&m] { m.capture_loop(m.range); });
  if (m.usb) m.usb->start();
  return {};
}

void Pipeline::stop() noexcept {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) {
    for (auto& th : m.threads) {
      if (th.joinable()) th.join();
    }
    return;
  }
  if (m.usb) m.usb->stop();
  // Wake every consumer so each thread sees the flag within one poll period; then join producer-first.
  m.colour.out->wake();
  m.range.out->wake();
  m.fusion_input.notify_all();
  m.pairs->wake();
  for (auto& e : m.to_sift) e->wake();
  for (auto& e : m.from_sift) e->wake();
  m.to_broadcast->wake();
  if (m.to_offload) {
    m.to_offload->wake();
    m.from_offload->wake();
  }
  for (auto it = m.threads.rbegin(); it != m.threads.rend(); ++it) {
    if (it->joinable()) it->join();
  }
  m.threads.clear();
  for (Impl::Source* src : {&m.colour, &m.range}) (void)src->cam->stop();
  // Drain: whatever is still queued goes back to its pool.
  while (auto t = m.colour.out->try_pop()) m.colour.pool->release(t->index);
  while (auto t = m.range.out->try_pop()) m.range.pool->release(t->index);
  while (auto t = m.pairs->try_pop()) m.release_pair(*t);
  for (auto& e : m.to_sift) {
    while (auto t = e->try_pop()) m.job_pool->release(*t);
  }
  for (auto& e : m.from_sift) {
    while (auto t = e->try_pop()) m.job_pool->release(*t);
  }
  while (auto t = m.to_broadcast->try_pop()) m.job_pool->release(*t);
  for (Edge<JobToken>* e : {m.to_offload.get(), m.from_offload.get()}) {
    if (e == nullptr) continue;
    while (auto t = e->try_pop()) m.job_pool->release(*t);
  }
  // The taps' threads may still hold camera buffers (a pending pair or raw frame): back before the pools go.
  m.tap->release_buffers();
}

bool Pipeline::all_running() const noexcept {
  for (auto& r : impl_->records) {
    if (r->source ? r->perf.cycles() == 0 : r->perf.heartbeat_ns() == 0) return false;
  }
  return true;
}

std::string Pipeline::not_running() const {
  std::string out;
  for (auto& r : impl_->records) {
    if (r->source ? r->perf.cycles() == 0 : r->perf.heartbeat_ns() == 0) out += (out.empty() ? "" : ", ") + r->name;
  }
  return out;
}

Status Pipeline::apply(const config::RuntimeParams& p) {
  if (auto st = validate_stage_options(impl_->cfg, p, *impl_->database, impl_->colour_k, impl_->range_k); !st) {
    return std::unexpected(st.error());
  }
  {
    std::lock_guard lock(impl_->params_mu);
    impl_->params = p;
  }
  impl_->params_gen.fetch_add(1, std::memory_order_release);
  return {};
}

config::RuntimeParams Pipeline::params() const {
  std::lock_guard lock(impl_->params_mu);
  return impl_->params;
}

std::vector<StageView> Pipeline::stages() const {
  std::vector<StageView> out;
  const Nanos now = monotonic_ns();
  for (auto& r : impl_->records) {
    StageView v;
    v.name = r->name;
    v.source = r->source;
    v.perf = r->perf.snapshot();
    const Nanos since = r->rate_since_ns.load(std::memory_order_relaxed);
    if (since == 0 || now - since >= 1'000'000'000) {
      const std::uint64_t c0 = r->rate_cycles.exchange(v.perf.cycles, std::memory_order_relaxed);
      if (since != 0)
        r->rate_hz.store(static_cast<double>(v.perf.cycles - c0) * 1e9 / static_cast<double>(now - since));
      r->rate_since_ns.store(now, std::memory_order_relaxed);
    }
    v.perf.fps = r->rate_hz.load(std::memory_order_relaxed);
    if (r->queue_size) v.queue_size = r->queue_size();
    v.queue_capacity = r->queue_capacity;
    if (r->queue_drops) v.queue_drops = r->queue_drops();
    const Nanos hb = r->source ? (v.perf.cycles ? v.perf.last_cycle_end_ns : 0) : r->perf.heartbeat_ns();
    v.age_ns = hb == 0 ? -1 : now - hb;
    out.push_back(std::move(v));
  }
  return out;
}

PipelineTotals Pipeline::totals() const {
  const Impl& m = *impl_;
  PipelineTotals t;
  t.results = m.results.load(std::memory_order_relaxed);
  t.send_failures = m.sender ? m.sender->failures() : 0;
  t.dds_published = m.dds_published.load(std::memory_order_relaxed);
  t.dds_failures = m.dds_failures.load(std::memory_order_relaxed);
  t.offload.workers = m.offload_live.load(std::memory_order_relaxed);
  t.offload.sent = m.off_sent.load(std::memory_order_relaxed);
  t.offload.results = m.off_results.load(std::memory_order_relaxed);
  t.offload.resent = m.off_resent.load(std::memory_order_relaxed);
  t.offload.local = m.off_local.load(std::memory_order_relaxed);
  t.offload.duplicates = m.off_duplicates.load(std::memory_order_relaxed);
  t.offload.send_failures = m.off_send_failures.load(std::memory_order_relaxed);
  t.segment_drops = m.segment_drops.load(std::memory_order_relaxed);
  t.latency = m.latency.snapshot().work;
  t.accuracy = Accuracy{m.gt_segments.load(), m.gt_right.load(), m.gt_objects.load(), m.gt_objects_right.load()};
  t.params_generation = m.params_gen.load(std::memory_order_relaxed);
  t.sift_growths = m.sift_growths.load(std::memory_order_relaxed);
  t.sift_too_small = m.sift_too_small.load(std::memory_order_relaxed);
  return t;
}

std::vector<std::string> Pipeline::camera_names() const {
  return {impl_->colour.config.name, impl_->range.config.name};
}

Result<double> Pipeline::camera_request(std::string_view name, CameraMailbox::Op op, std::string_view key, double value,
                                        Nanos timeout_ns) {
  for (Impl::Source* src : {&impl_->colour, &impl_->range}) {
    if (src->config.name != name) continue;
    auto r = src->mailbox.request(op, key, value, timeout_ns);
    // The drivers name the camera in their own errors; the mailbox's own (timeout, busy) do not.
    if (!r && (r.error().code() == Errc::timeout || r.error().code() == Errc::busy))
      return std::unexpected(r.error().context("camera \"" + src->config.name + "\""));
    return r;
  }
  return fail(Errc::not_found, "no camera named \"" + std::string(name) + "\" (cameras: " + impl_->colour.config.name +
                                   ", " + impl_->range.config.name + ")");
}

Status Pipeline::post_usb_event(std::string_view name, bool arrived) {
  for (Impl::Source* src : {&impl_->colour, &impl_->range}) {
    if (src->config.name != name) continue;
    src->mailbox.post_usb_event(arrived);
    return {};
  }
  return fail(Errc::not_found, "no camera named \"" + std::string(name) + "\"");
}

bool Pipeline::usb_wrapped(std::string_view name) const {
  for (const Impl::Source* src : {&impl_->colour, &impl_->range})
    if (src->config.name == name) return src->inner != nullptr;
  return false;
}

std::uint64_t Pipeline::usb_reopens(std::string_view name) const {
  for (const Impl::Source* src : {&impl_->colour, &impl_->range})
    if (src->config.name == name) return src->usb_reopens.load(std::memory_order_relaxed);
  return 0;
}

std::uint64_t Pipeline::usb_removals(std::string_view name) const {
  for (const Impl::Source* src : {&impl_->colour, &impl_->range})
    if (src->config.name == name) return src->usb_removals.load(std::memory_order_relaxed);
  return 0;
}

Status Pipeline::stall_camera(std::string_view name, Nanos duration_ns) {
  for (Impl::Source* src : {&impl_->colour, &impl_->range}) {
    if (src->config.name != name) continue;
    if (src->synthetic == nullptr)
      return fail(Errc::unsupported, "camera \"" + std::string(name) + "\" is not synthetic");
    src->synthetic->stall(duration_ns);
    RS_LOG(notice, "camera", "%s: stalled on request for %.0f ms", src->config.name.c_str(), ns_to_ms(duration_ns));
    return {};
  }
  return fail(Errc::not_found, "no camera named \"" + std::string(name) + "\"");
}

}  // namespace rangesift::daemon
