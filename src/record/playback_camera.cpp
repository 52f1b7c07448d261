#include "record/playback_camera.hpp"

#include <cstring>

#include "base/log.hpp"

namespace rangesift::record {

PlaybackSession::PlaybackSession(Key, std::unique_ptr<Reader> reader, const PlaybackOptions& options)
    : reader_(std::move(reader)), options_(options) {}

Result<std::shared_ptr<PlaybackSession>> PlaybackSession::open(const std::string& path,
                                                               const PlaybackOptions& options) {
  auto reader = Reader::open(path);
  if (!reader) return std::unexpected(reader.error());
  return std::make_shared<PlaybackSession>(Key{}, std::move(*reader), options);
}

const StreamInfo* PlaybackSession::find_stream(const std::string& name, StreamRole role) const noexcept {
  for (const auto& s : header().streams) {
    if (name.empty() ? s.role == role : s.name == name) return &s;
  }
  return nullptr;
}

void PlaybackSession::claim(std::uint16_t stream) {
  std::lock_guard lock(mutex_);
  claimed_.insert(stream);
}

void PlaybackSession::restart_clock() {
  std::lock_guard lock(mutex_);
  base_ns_ = -1;
}

void PlaybackSession::set_pacing(std::function<bool(std::uint64_t)> done, Nanos give_up_ns) {
  std::lock_guard lock(mutex_);
  if (options_.real_time) return;
  done_ = std::move(done);
  pace_give_up_ns_ = give_up_ns;
}

bool PlaybackSession::finished() const {
  std::lock_guard lock(mutex_);
  return finished_;
}

std::string PlaybackSession::end_message() const {
  std::lock_guard lock(mutex_);
  return end_message_;
}

std::uint64_t PlaybackSession::loops() const {
  std::lock_guard lock(mutex_);
  return loops_;
}

void PlaybackSession::load_locked() {
  while (!have_current_ && !finished_) {
    const ParseStatus s = reader_->next(current_);
    if (s == ParseStatus::ok) {
      if (reader_->header().find(current_.meta.stream_id) != nullptr && claimed_.contains(current_.meta.stream_id)) {
        have_current_ = true;
      }
      continue;
    }
    end_status_ = s;
    end_message_ = reader_->message();
    if (s != ParseStatus::end && !warned_damage_) {
      // A damaged or cut recording plays up to its last good record, said once per session.
      RS_LOG(warning, "playback", "%s (playing records before it)", end_message_.c_str());
      warned_damage_ = true;
    }
    if (options_.loop && reader_->records() > 0) {
      // The next pass plays right after the last record, one recorded frame gap later.
      loop_offset_ += (last_t_ - rec_t0_) + (last_gap_ > 0 ? last_gap_ : 1);
      ++loops_;
      reader_->rewind();
      continue;
    }
    finished_ = true;
  }
}

Result<PooledBuffer> PlaybackSession::take(std::uint16_t stream, std::uint32_t camera_id, FramePool& pool,
                                           Nanos timeout_ns) {
  const Nanos deadline = monotonic_ns() + timeout_ns;
  std::unique_lock lock(mutex_);
  for (;;) {
    load_locked();
    if (finished_) return fail(Errc::not_found, "end of recording: " + end_message_);
    if (current_.meta.stream_id == stream) break;
    // Another camera's record is next: wait until it is taken.
    if (changed_.wait_for(lock, std::chrono::nanoseconds(deadline - monotonic_ns())) == std::cv_status::timeout) {
      return fail(Errc::timeout, "playback: waiting for another stream's record");
    }
  }
  if (done_) {
    // Lossless fast replay: a new pair starts only once the pipeline has finished the pairs before it.
    std::uint64_t lowest = ~0ull, mine = handed_[stream];
    for (const auto s : claimed_) lowest = std::min(lowest, handed_[s]);
    if (mine == lowest) {
      if (pace_record_ != current_.index) {
        pace_record_ = current_.index;
        pace_since_ = monotonic_ns();
      }
      // Pairs the pipeline never formed (the fuser rejected a gap) are written off, so one does not stall the rest.
      const std::uint64_t expect = lowest - std::min(lowest, pace_missing_);
      while (!done_(expect)) {
        if (monotonic_ns() - pace_since_ >= pace_give_up_ns_) {
          ++pace_missing_;
          RS_LOG(notice, "playback", "pair %llu not through the pipeline after %.0f s: going on without it",
                 static_cast<unsigned long long>(expect), static_cast<double>(pace_give_up_ns_) / 1e9);
          break;
        }
        if (monotonic_ns() >= deadline) return fail(Errc::timeout, "playback: pipeline busy with the previous pair");
        lock.unlock();
        sleep_until_ns(monotonic_ns() + 200'000);
        lock.lock();
      }
    }
    ++handed_[stream];
  }
  const FrameRecord& rec = current_.meta;
  if (current_.index == 0 && loops_ == 0 && base_ns_ < 0) rec_t0_ = rec.t_capture_ns;
  if (base_ns_ < 0) base_ns_ = monotonic_ns() - (rec.t_capture_ns + loop_offset_ - rec_t0_);
  const Nanos play_at = base_ns_ + (rec.t_capture_ns + loop_offset_ - rec_t0_);
  if (options_.real_time) {
    while (monotonic_ns() < play_at) {
      if (play_at > deadline) {
        // Due after this call's timeout: wait the timeout out (like a camera between frames).
        lock.unlock();
        sleep_until_ns(deadline);
        return fail(Errc::timeout, "playback: next frame not due yet");
      }
      lock.unlock();
      sleep_until_ns(play_at);
      lock.lock();
    }
  }
  // Consume the record, whatever happens to it below.
  have_current_ = false;
  if (last_t_ != 0 && rec.t_capture_ns > last_t_) last_gap_ = rec.t_capture_ns - last_t_;
  last_t_ = rec.t_capture_ns;
  changed_.notify_all();
  auto buffer = PooledBuffer::acquire(pool);
  if (!buffer) return fail(Errc::exhausted, "playback: frame pool '" + pool.name() + "' empty");
  if (current_.image.size() > pool.buffer_bytes()) {
    return fail(Errc::invalid_argument, "playback: record " + std::to_string(current_.index) + " (" +
                                            std::to_string(current_.image.size()) + " bytes) larger than pool '" +
                                            pool.name() + "' buffers (" + std::to_string(pool.buffer_bytes()) + ")");
  }
  std::memcpy(buffer->data().data(), current_.image.data(), current_.image.size());
  FrameMeta& m = buffer->meta();
  m.camera_id = camera_id;
  m.frame_id = rec.frame_id;
  m.t_capture_ns = play_at;
  m.t_dequeue_ns = monotonic_ns();
  m.format = rec.format;
  m.status = rec.status;
  m.width = rec.width;
  m.height = rec.height;
  m.stride = rec.width * pixel_bytes(rec.format);
  m.range_unit_mm = rec.range_unit_mm;
  m.range_invalid_high = rec.range_invalid_high;
  return std::move(*buffer);
}

PlaybackCamera::PlaybackCamera(std::shared_ptr<PlaybackSession> session, std::uint16_t stream, std::string name,
                               std::uint32_t camera_id)
    : session_(std::move(session)),
      stream_(session_->header().find(stream)),
      name_(std::move(name)),
      camera_id_(camera_id) {
  session_->claim(stream);
}

Status PlaybackCamera::open() { return {}; }

Status PlaybackCamera::configure(const camera::Settings& settings) {
  if ((settings.width != 0 && settings.width != stream_->width) ||
      (settings.height != 0 && settings.height != stream_->height)) {
    return fail(Errc::invalid_argument, "camera '" + name_ + "': configured " + std::to_string(settings.width) + "x" +
                                            std::to_string(settings.height) + " but stream '" + stream_->name +
                                            "' was recorded at " + std::to_string(stream_->width) + "x" +
                                            std::to_string(stream_->height));
  }
  // Playback delivers what was recorded; the format is only checked (a range stream stays range).
  const bool range_recorded = stream_->format == PixelFormat::range_u16 || stream_->format == PixelFormat::range_f32;
  const bool range_wanted = settings.format == PixelFormat::range_u16 || settings.format == PixelFormat::range_f32;
  if (range_recorded != range_wanted && settings.format != PixelFormat::bgr8) {
    return fail(Errc::invalid_argument, "camera '" + name_ + "': format " + std::string(to_string(settings.format)) +
                                            " requested, stream '" + stream_->name + "' holds " +
                                            std::string(to_string(stream_->format)));
  }
  return {};
}

Status PlaybackCamera::start() {
  // The session's clock starts with its first frame, shared by all its cameras: restarting it here would shift
  // this camera against the others.
  started_ = true;
  return {};
}

Result<PooledBuffer> PlaybackCamera::dequeue(FramePool& pool, Nanos timeout_ns) {
  if (!started_) return fail(Errc::invalid_argument, "camera '" + name_ + "': dequeue before start");
  auto frame = session_->take(stream_->id, camera_id_, pool, timeout_ns);
  if (frame) {
    ++stats_.completed;
    return frame;
  }
  switch (frame.error().code()) {
    case Errc::timeout:
      ++stats_.timeouts;
      break;
    case Errc::exhausted:
      ++stats_.underruns;
      break;
    case Errc::not_found:
      if (!said_end_) {
        RS_LOG(notice, "playback", "camera '%s': %s", name_.c_str(), frame.error().what().c_str());
        said_end_ = true;
      }
      // Behave like an idle camera: no frames, no busy loop.
      sleep_until_ns(monotonic_ns() + timeout_ns);
      ++stats_.timeouts;
      return fail(Errc::timeout, frame.error().what());
    default:
      ++stats_.failures;
      break;
  }
  return frame;
}

Status PlaybackCamera::recover(camera::RecoveryStep step) {
  if (step == camera::RecoveryStep::requeue) return {};
  return fail(Errc::unsupported, "playback: recovery step " + std::string(camera::to_string(step)));
}

Status PlaybackCamera::stop() {
  started_ = false;
  return {};
}

camera::Stats PlaybackCamera::stats() const { return stats_; }

Status PlaybackCamera::set_parameter(std::string_view name, double) {
  return fail(Errc::unsupported, "playback camera '" + name_ + "': no parameter '" + std::string(name) + "'");
}

void PlaybackSessions::set_pacing(const std::function<bool(std::uint64_t)>& done) {
  for (auto& [path, session] : sessions_) session->set_pacing(done);
}

Result<std::unique_ptr<PlaybackCamera>> PlaybackSessions::make_camera(const camera::CameraConfig& config,
                                                                      std::uint32_t camera_id) {
  if (config.device.empty()) {
    return fail(Errc::invalid_argument, "camera '" + config.name + "': driver playback needs device = recording path");
  }
  PlaybackOptions options;
  if (auto it = config.params.find("fast"); it != config.params.end()) options.real_time = it->second == 0;
  if (auto it = config.params.find("loop"); it != config.params.end()) options.loop = it->second != 0;
  auto& session = sessions_[config.device];
  if (!session) {
    auto opened = PlaybackSession::open(config.device, options);
    if (!opened) return std::unexpected(opened.error().context("camera '" + config.name + "'"));
    session = std::move(*opened);
  }
  std::string stream_name;
  if (auto it = config.options.find("stream"); it != config.options.end()) stream_name = it->second;
  const StreamRole role = config.role == camera::Role::range ? StreamRole::range : StreamRole::colour;
  const StreamInfo* stream = session->find_stream(stream_name, role);
  if (stream == nullptr) {
    return fail(Errc::not_found,
                "camera '" + config.name + "': recording " + config.device + " has no " +
                    (stream_name.empty() ? std::string(to_string(role)) + " stream" : "stream '" + stream_name + "'"));
  }
  return std::make_unique<PlaybackCamera>(session, stream->id, config.name, camera_id);
}

}  // namespace rangesift::record
