#pragma once
// Recording playback as a camera (`driver = "playback"`): the daemon runs on recorded frames exactly as on live
// ones. Cameras that play streams of one file share a PlaybackSession, which hands records out in file order
// (a camera waits until the next record is its own), so colour/range interleaving — and with it the fuser's
// pairing — is the recorded one in both real-time and as-fast-as-possible mode.
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "base/error.hpp"
#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "record/reader.hpp"

namespace rangesift::record {

struct PlaybackOptions {
  bool real_time = true;  // honour recorded timing; false = as fast as the consumers take frames
  bool loop = false;      // start over at the end (timestamps keep rising)
};

class PlaybackSession {
 public:
  static Result<std::shared_ptr<PlaybackSession>> open(const std::string& path, const PlaybackOptions& options);

  [[nodiscard]] const RecordingHeader& header() const noexcept { return reader_->header(); }
  [[nodiscard]] const PlaybackOptions& options() const noexcept { return options_; }
  // The stream named `name` (or, if empty, the first of `role`); nullptr if none.
  [[nodiscard]] const StreamInfo* find_stream(const std::string& name, StreamRole role) const noexcept;

  // Cameras say which streams they play; records of unclaimed streams are skipped.
  void claim(std::uint16_t stream);
  // Waits up to `timeout_ns` until the next record is of `stream` (and, in real time, until it is due), and
  // copies it into a buffer of `pool`. Errc::timeout while waiting, Errc::exhausted if the pool is empty (the
  // record is dropped, as a live camera would), Errc::not_found once the recording is over (not looping).
  Result<PooledBuffer> take(std::uint16_t stream, std::uint32_t camera_id, FramePool& pool, Nanos timeout_ns);
  // Restart timing at the current record (after a pause, e.g. stop/start).
  void restart_clock();
  // Lossless fast replay. `done(n)` tells whether the pipeline has finished the first n pairs it got (segmented,
  // every segment's result sent). With it set, as-fast-as-possible playback starts the next pair (a record of a
  // stream no other stream is behind) only once done(pairs handed out so far): drop-oldest queues never drop and
  // every recorded pair is processed once, in the recorded pairing. A wait longer than `give_up_ns` (a pair the
  // fuser rejected, say) goes on regardless. Real-time playback ignores this (recorded timing paces it).
  void set_pacing(std::function<bool(std::uint64_t)> done, Nanos give_up_ns = 10'000'000'000);

  [[nodiscard]] bool finished() const;
  // How the pass ended ("complete: N records", or the damage report naming the last good record).
  [[nodiscard]] std::string end_message() const;
  [[nodiscard]] std::uint64_t loops() const;

  class Key {
    friend class PlaybackSession;
    Key() = default;
  };
  PlaybackSession(Key, std::unique_ptr<Reader> reader, const PlaybackOptions& options);

 private:
  // With the lock held: makes current_ the next claimed record, or sets finished_.
  void load_locked();

  std::unique_ptr<Reader> reader_;
  PlaybackOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::set<std::uint16_t> claimed_;
  FrameView current_;
  bool have_current_ = false;
  bool finished_ = false;
  bool warned_damage_ = false;
  ParseStatus end_status_ = ParseStatus::ok;
  std::string end_message_;
  Nanos base_ns_ = -1;  // monotonic time at which recorded time rec_t0_ plays
  Nanos rec_t0_ = 0;
  Nanos loop_offset_ = 0;  // added to recorded times after each loop
  Nanos last_t_ = 0;
  Nanos last_gap_ = 0;
  std::uint64_t loops_ = 0;
  std::function<bool(std::uint64_t)> done_;  // set_pacing(); empty = no pacing
  Nanos pace_give_up_ns_ = 0;
  std::map<std::uint16_t, std::uint64_t> handed_;  // records handed out per claimed stream (pacing)
  std::uint64_t pace_missing_ = 0;                 // pairs given up on (never formed by the pipeline)
  std::uint64_t pace_record_ = ~0ull;              // the record whose pacing wait started at pace_since_
  Nanos pace_since_ = 0;
};

class PlaybackCamera final : public camera::Camera {
 public:
  PlaybackCamera(std::shared_ptr<PlaybackSession> session, std::uint16_t stream, std::string name,
                 std::uint32_t camera_id);

  [[nodiscard]] std::string_view name() const noexcept override { return name_; }
  Status open() override;
  Status configure(const camera::Settings& settings) override;
  Status start() override;
  Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) override;
  Status recover(camera::RecoveryStep step) override;
  Status stop() override;
  [[nodiscard]] camera::Stats stats() const override;
  Status set_parameter(std::string_view name, double value) override;

  [[nodiscard]] const StreamInfo& stream() const noexcept { return *stream_; }

 private:
  std::shared_ptr<PlaybackSession> session_;
  const StreamInfo* stream_;
  std::string name_;
  std::uint32_t camera_id_;
  bool started_ = false;
  bool said_end_ = false;
  camera::Stats stats_;
};

// Opens each recording once for all the cameras that play it (the daemon owns one of these for its cameras).
class PlaybackSessions {
 public:
  // From a `[[camera]]` table with driver = "playback": device = recording path; options.stream = stream name
  // (default: the first stream of the camera's role); params.fast = 1 (as fast as possible), params.loop = 1.
  Result<std::unique_ptr<PlaybackCamera>> make_camera(const camera::CameraConfig& config, std::uint32_t camera_id);
  // Paces every as-fast-as-possible session to the pipeline (PlaybackSession::set_pacing).
  void set_pacing(const std::function<bool(std::uint64_t)>& done);

 private:
  std::map<std::string, std::shared_ptr<PlaybackSession>> sessions_;
};

}  // namespace rangesift::record
