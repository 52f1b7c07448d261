#include "tap/iceoryx_tap.hpp"

#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <new>
#include <utility>

#include "base/log.hpp"

extern char** environ;

namespace rangesift::tap {
namespace {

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

// The helper executable: RANGESIFT_TAP_HELPER, else the one installed beside this executable (<prefix>/sbin ->
// <prefix>/libexec/rangesift: the package installs to /usr while a plain build's prefix is /usr/local), else the
// configured install path, else (a binary of this build tree) the build tree's.
Result<std::string> find_helper(const TapOptions& options) {
  if (!options.helper_path.empty()) return options.helper_path;
  if (const char* v = std::getenv("RANGESIFT_TAP_HELPER"); v != nullptr && *v != '\0') return std::string(v);
  char exe[4096] = {};
  const auto n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    const std::string_view exe_path(exe, static_cast<std::size_t>(n));
    const auto slash = exe_path.rfind('/');
    if (slash != std::string_view::npos) {
      std::string beside(exe_path.substr(0, slash + 1));
      beside += RANGESIFT_TAP_HELPER_RELATIVE;
      if (::access(beside.c_str(), X_OK) == 0) return beside;
    }
  }
  if (::access(RANGESIFT_TAP_HELPER_INSTALLED, X_OK) == 0) return std::string(RANGESIFT_TAP_HELPER_INSTALLED);
  const std::string_view build_dir = RANGESIFT_BINARY_DIR "/";
  if (n > 0 && std::string_view(exe, static_cast<std::size_t>(n)).starts_with(build_dir) &&
      ::access(RANGESIFT_TAP_HELPER_BUILD, X_OK) == 0) {
    return std::string(RANGESIFT_TAP_HELPER_BUILD);
  }
  return fail(Errc::not_found, std::string("taps: no tap publisher helper (set RANGESIFT_TAP_HELPER; looked for ") +
                                   RANGESIFT_TAP_HELPER_INSTALLED + ")");
}

}  // namespace

IceoryxTapSink::IceoryxTapSink(Key, const TapOptions& options, std::uint64_t max_payload, shm::Region region)
    : options_(options), max_payload_(max_payload), region_(std::move(region)) {
  if (options_.runtime_name.empty()) options_.runtime_name = options_.instance + "-" + std::to_string(::getpid());
  worker_ = std::thread([this] { run(); });
}

IceoryxTapSink::~IceoryxTapSink() {
  stop_.store(true);
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
  const int pid = helper_pid_.load();
  if (pid > 0) {
    // SIGTERM: the helper leaves RouDi properly; bounded, then SIGKILL.
    ::kill(pid, SIGTERM);
    const Nanos end = monotonic_ns() + 2'000'000'000;
    while (monotonic_ns() < end && ::waitpid(pid, nullptr, WNOHANG) == 0) sleep_until_ns(monotonic_ns() + 5'000'000);
    if (::kill(pid, 0) == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
}

Result<std::unique_ptr<IceoryxTapSink>> IceoryxTapSink::create(const TapOptions& options) {
  auto pools = read_roudi_mempools(options.roudi_config);
  if (!pools) return std::unexpected(pools.error().context("taps"));
  const std::uint64_t max_payload = largest_payload(*pools);
  const std::uint64_t fused = align8(sizeof(WireFused)) + options.max_fused_image_bytes + 8;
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
  auto helper = find_helper(options);
  if (!helper) return std::unexpected(helper.error());
  shm::Region::Layout layout;
  const auto fits = [&](std::uint64_t n) { return static_cast<std::uint32_t>(std::min(n, max_payload)); };
  layout.slot_bytes[static_cast<std::size_t>(shm::Channel::fused)] = fits(fused);
  layout.slot_bytes[static_cast<std::size_t>(shm::Channel::raw)] = fits(fused);  // one frame <= a pair
  layout.slot_bytes[static_cast<std::size_t>(shm::Channel::segments)] = fits(segment);
  layout.slot_bytes[static_cast<std::size_t>(shm::Channel::results)] = fits(sizeof(WireResult));
  auto region = shm::Region::create(layout);
  if (!region) return std::unexpected(region.error().context("taps"));
  TapOptions o = options;
  o.helper_path = *helper;
  return std::make_unique<IceoryxTapSink>(Key{}, o, max_payload, std::move(*region));
}

TapStats IceoryxTapSink::stats() const noexcept {
  TapStats s;
  for (std::size_t c = 0; c < shm::kChannels; ++c) {
    const auto& ch = region_.channel(static_cast<shm::Channel>(c));
    s.published += ch.published.load(std::memory_order_relaxed);
    s.loan_failed += ch.loan_failed.load(std::memory_order_relaxed);
  }
  s.dropped = dropped_.load();
  s.too_large = too_large_.load();
  s.helper_starts = helper_starts_.load();
  return s;
}

int IceoryxTapSink::helper_pid() const noexcept { return helper_pid_.load(); }

bool IceoryxTapSink::wanted(shm::Channel c) const noexcept {
  return live_.load(std::memory_order_acquire) && region_.channel(c).subscribers.load(std::memory_order_relaxed) != 0;
}

void IceoryxTapSink::spawn_helper() noexcept {
  ++generation_;
  runtime_name_ = options_.runtime_name + "-" + std::to_string(generation_);
  region_.header().ready.store(0);
  const std::string fd_arg = "3", parent = std::to_string(::getpid());
  std::string path = options_.helper_path;
  std::string a_fd = "--fd", a_inst = "--instance", a_name = "--name", a_parent = "--parent";
  std::string instance = options_.instance, name = runtime_name_, fd_val = fd_arg, parent_val = parent;
  char* argv[] = {path.data(),   a_fd.data(), fd_val.data(),   a_inst.data(),     instance.data(),
                  a_name.data(), name.data(), a_parent.data(), parent_val.data(), nullptr};
  posix_spawn_file_actions_t fa;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&fa);
  posix_spawnattr_init(&attr);
  // The region on fd 3 (dup2 clears close-on-exec); the daemon's blocked signals and handlers stay behind.
  posix_spawn_file_actions_adddup2(&fa, region_.fd(), 3);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, path.c_str(), &fa, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    RS_LOG(err, "tap", "cannot start the tap publisher %s: %s (taps stay off)", path.c_str(), std::strerror(rc));
    next_spawn_ = monotonic_ns() + 10 * options_.retry_ns;
    return;
  }
  helper_pid_.store(pid);
  helper_started_ = monotonic_ns();
  helper_starts_.fetch_add(1);
  RS_LOG(info, "tap", "RouDi answers: started tap publisher pid %d as '%s'", static_cast<int>(pid), name.c_str());
}

void IceoryxTapSink::reap_helper(bool wait) noexcept {
  const int pid = helper_pid_.load();
  if (pid <= 0) return;
  int st = 0;
  const pid_t r = ::waitpid(pid, &st, wait ? 0 : WNOHANG);
  if (r == 0 || (r < 0 && errno == EINTR)) return;
  const bool was_live = live_.exchange(false, std::memory_order_acq_rel);
  region_.header().ready.store(0);
  helper_pid_.store(-1);
  const Nanos lived = monotonic_ns() - helper_started_;
  // Quick deaths with RouDi up (a broken install): retry slowly rather than every second.
  next_spawn_ = monotonic_ns() + (lived < 5'000'000'000 && !was_live ? 10 : 1) * options_.retry_ns;
  if (r == pid && WIFEXITED(st) && WEXITSTATUS(st) == 3) {
    RS_LOG(warning, "tap", "RouDi went away: taps off, re-attaching when RouDi answers again");
  } else if (r == pid && WIFSIGNALED(st)) {
    RS_LOG(warning, "tap", "tap publisher pid %d ended by signal %d: taps off, restarting it", pid, WTERMSIG(st));
  } else {
    RS_LOG(warning, "tap", "tap publisher pid %d exited (status %d): taps off, restarting it when RouDi answers", pid,
           r == pid && WIFEXITED(st) ? WEXITSTATUS(st) : -1);
  }
  // The helper's own unix socket (/tmp/<runtime name>) stays behind when it had to leave without RouDi.
  const std::string sock = "/tmp/" + runtime_name_;
  struct stat sb {};
  if (::lstat(sock.c_str(), &sb) == 0 && S_ISSOCK(sb.st_mode)) ::unlink(sock.c_str());
  said_absent_ = false;
}

void IceoryxTapSink::supervise(Nanos now) noexcept {
  reap_helper(false);
  if (helper_pid_.load() > 0) {
    if (!live_.load() && region_.header().ready.load(std::memory_order_acquire) == 1) {
      live_.store(true, std::memory_order_release);
      RS_LOG(notice, "tap", "attached to RouDi as '%s': taps on (instance '%s')", runtime_name_.c_str(),
             options_.instance.c_str());
    } else if (!live_.load() && now - helper_started_ > options_.helper_start_timeout_ns) {
      RS_LOG(warning, "tap", "tap publisher did not register with RouDi within %.0f s: killing it",
             static_cast<double>(options_.helper_start_timeout_ns) / 1e9);
      ::kill(helper_pid_.load(), SIGKILL);
      reap_helper(true);
    }
    return;
  }
  if (now < next_spawn_) return;
  next_spawn_ = now + options_.retry_ns;
  if (!roudi_present()) {
    if (!said_absent_) {
      RS_LOG(notice, "tap", "RouDi not running: pipeline runs without taps, attaching when it starts");
      said_absent_ = true;
    }
    return;
  }
  spawn_helper();
}

void IceoryxTapSink::run() noexcept {
  // Below the pipeline: SCHED_BATCH never preempts on wake-up, so the stage that wakes this thread keeps its CPU
  // (without it a 2-core machine ran the 6 MB copy inside the fusion thread's time slice); nice 5 on top.
  const sched_param batch{};
  (void)::sched_setscheduler(0, SCHED_BATCH, &batch);  // 0 = the calling thread on Linux
  (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 5);
  while (!stop_.load()) {
    supervise(monotonic_ns());
    // Pairs handed over by the fusion thread: copy them into the region here, off the pipeline threads.
    const auto epoch = wake_.epoch();
    std::unique_lock copying(copying_mutex_);
    for (;;) {
      Job job;
      {
        std::lock_guard lock(jobs_mutex_);
        if (job_count_ == 0) break;
        job = std::move(jobs_[--job_count_]);
      }
      if (wanted(shm::Channel::fused)) {
        std::lock_guard lock(fused_mutex_);
        write_fused(job.id, job.a.meta(), job.a.data(), job.b.meta(), job.b.data());
      }
    }  // the job's buffers go back to the pool here
    // Raw frames handed over by the capture threads, the same way.
    for (std::size_t stream = 0; stream < kRawStreams; ++stream) {
      PooledBuffer frame;
      {
        std::lock_guard lock(jobs_mutex_);
        frame = std::move(raw_jobs_[stream]);
      }
      if (frame && wanted(shm::Channel::raw)) {
        std::lock_guard lock(raw_mutex_);
        write_raw(static_cast<std::uint16_t>(stream), frame.meta(), frame.data());
      }
    }
    copying.unlock();
    wake_.wait(epoch, std::min<Nanos>(options_.retry_ns, 100'000'000));
  }
}

void IceoryxTapSink::release_buffers() noexcept {
  std::array<Job, kPending> pending;
  std::array<PooledBuffer, kRawStreams> raw;
  {
    std::lock_guard lock(jobs_mutex_);
    for (std::size_t i = 0; i < job_count_; ++i) pending[i] = std::move(jobs_[i]);
    job_count_ = 0;
    raw.swap(raw_jobs_);
  }
  // A job the thread has already taken is back in its pool once the thread lets go of this.
  std::lock_guard copying(copying_mutex_);
}  // `pending` and `raw` go back to their pools here, while the pools still exist

void IceoryxTapSink::on_roudi_shutdown() noexcept {
  // The daemon is not registered with RouDi (its helper is): nothing to leave. RouDi SIGTERMs the helper.
}

void IceoryxTapSink::on_fused(std::uint64_t fused_id, const PooledBuffer& colour, const PooledBuffer& range) noexcept {
  if (!wanted(shm::Channel::fused) || !colour || !range) return;
  std::unique_lock lock(jobs_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;  // the thread is taking the pending pair right now: drop rather than wait
  }
  Job evicted;
  if (job_count_ == kPending) {
    evicted = std::move(jobs_[kPending - 1]);  // the older pair; its buffers return to the pool below
    --job_count_;
    dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  jobs_[job_count_++] = Job{fused_id, colour.share(), range.share()};
  lock.unlock();
  wake_.notify();
}

void IceoryxTapSink::on_raw(std::uint16_t stream_id, const PooledBuffer& frame) noexcept {
  if (!wanted(shm::Channel::raw) || !frame) return;
  if (stream_id >= kRawStreams) {
    auto f = frame.share();
    on_raw_copy(stream_id, f.meta(), f.data());
    return;
  }
  std::unique_lock lock(jobs_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;  // the thread is taking the pending frames right now: drop rather than wait
  }
  if (raw_jobs_[stream_id]) dropped_.fetch_add(1, std::memory_order_relaxed);  // the older frame of this camera
  PooledBuffer evicted = std::exchange(raw_jobs_[stream_id], frame.share());
  lock.unlock();
  wake_.notify();
}  // an evicted frame goes back to its pool here, outside the lock

void IceoryxTapSink::on_fused_copy(std::uint64_t fused_id, const FrameMeta& colour,
                                   std::span<const std::byte> colour_pixels, const FrameMeta& range,
                                   std::span<const std::byte> range_pixels) noexcept {
  if (!wanted(shm::Channel::fused)) return;
  std::unique_lock lock(fused_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  write_fused(fused_id, colour, colour_pixels, range, range_pixels);
}

void IceoryxTapSink::on_raw_copy(std::uint16_t stream_id, const FrameMeta& meta,
                                 std::span<const std::byte> pixels) noexcept {
  if (!wanted(shm::Channel::raw)) return;
  std::unique_lock lock(raw_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  write_raw(stream_id, meta, pixels);
}

bool IceoryxTapSink::write_fused(std::uint64_t fused_id, const FrameMeta& c, std::span<const std::byte> cpix,
                                 const FrameMeta& r, std::span<const std::byte> rpix) noexcept {
  const std::size_t c_off = align8(sizeof(WireFused));
  const std::size_t r_off = align8(c_off + packed_bytes(c));
  const std::size_t total = r_off + packed_bytes(r);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  auto* base = region_.try_begin(shm::Channel::fused, total);
  if (base == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);  // the helper is behind
    return false;
  }
  WireFused head;
  head.header.kind = WireKind::fused;
  head.header.sequence = seq_fused_++;
  head.fused_id = fused_id;
  head.colour = wire_image(c, static_cast<std::uint32_t>(c_off));
  head.range = wire_image(r, static_cast<std::uint32_t>(r_off));
  if (!pack_rows(base + c_off, c, cpix) || !pack_rows(base + r_off, r, rpix)) return false;
  head.header.t_publish_ns = monotonic_ns();
  std::memcpy(base, &head, sizeof head);
  region_.commit(shm::Channel::fused, total);
  return true;
}

bool IceoryxTapSink::write_raw(std::uint16_t stream_id, const FrameMeta& m, std::span<const std::byte> pix) noexcept {
  const std::size_t off = align8(sizeof(WireRaw));
  const std::size_t total = off + packed_bytes(m);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  auto* base = region_.try_begin(shm::Channel::raw, total);
  if (base == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  WireRaw head;
  head.header.kind = WireKind::raw;
  head.header.sequence = seq_raw_++;
  head.stream_id = stream_id;
  head.image = wire_image(m, static_cast<std::uint32_t>(off));
  if (!pack_rows(base + off, m, pix)) return false;
  head.header.t_publish_ns = monotonic_ns();
  std::memcpy(base, &head, sizeof head);
  region_.commit(shm::Channel::raw, total);
  return true;
}

void IceoryxTapSink::on_segment(const SegmentInfo& s) noexcept {
  if (!wanted(shm::Channel::segments)) return;
  std::unique_lock lock(segment_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::size_t off = align8(sizeof(WireSegment));
  const bool has_image = s.image.meta != nullptr && !s.image.pixels.empty();
  const std::size_t total = off + (has_image ? packed_bytes(*s.image.meta) : 0);
  if (total > max_payload_) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto* base = region_.try_begin(shm::Channel::segments, total);
  if (base == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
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
  region_.commit(shm::Channel::segments, total);
}

void IceoryxTapSink::on_result(const ResultInfo& r) noexcept {
  if (!wanted(shm::Channel::results)) return;
  std::unique_lock lock(result_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto* slot = region_.try_begin(shm::Channel::results, sizeof(WireResult));
  if (slot == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Constructed in the slot: WireResult is large (results + stage table), not worth a stack copy.
  auto* w = new (slot) WireResult{};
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
  region_.commit(shm::Channel::results, sizeof(WireResult));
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
