#pragma once
// Logging to stderr with syslog priority prefixes ("<3>" …) so journald files each line at its level.
// Levels per category come from RANGESIFT_LOG, e.g. "info" or "warning,sift=debug,camera=notice";
// read once at first use, immutable after that.
#include <cstdint>
#include <string_view>

#include "base/clock.hpp"

namespace rangesift::log {

// syslog(3) priorities.
enum class Level : int { emerg = 0, alert = 1, crit = 2, err = 3, warning = 4, notice = 5, info = 6, debug = 7 };

bool enabled(Level level, std::string_view category) noexcept;

// printf-style; one line per call, written with a single write(2) so lines from threads never interleave.
void write(Level level, std::string_view category, const char* fmt, ...) noexcept __attribute__((format(printf, 3, 4)));

// Parses a RANGESIFT_LOG-style spec; exposed for tests. Returns the level for `category` under `spec`.
Level level_for(std::string_view spec, std::string_view category) noexcept;

// For per-frame paths: at most `burst` lines per `period`; counts what it suppressed and reports the count with
// the next line it lets through. Owned by the caller (one per call site), not thread-safe.
class RateLimit {
 public:
  explicit RateLimit(Nanos period = 1'000'000'000, std::uint32_t burst = 1) noexcept : period_(period), burst_(burst) {}

  // True if a line may be written now; `suppressed()` then says how many were dropped before it.
  bool allow(Nanos now = monotonic_ns()) noexcept;
  [[nodiscard]] std::uint64_t suppressed() const noexcept { return suppressed_last_; }

 private:
  Nanos period_;
  std::uint32_t burst_;
  Nanos window_start_ = -1;
  std::uint32_t in_window_ = 0;
  std::uint64_t suppressed_now_ = 0;
  std::uint64_t suppressed_last_ = 0;
};

}  // namespace rangesift::log

#define RS_LOG(level, category, ...)                                                  \
  do {                                                                                \
    if (::rangesift::log::enabled(::rangesift::log::Level::level, category))          \
      ::rangesift::log::write(::rangesift::log::Level::level, category, __VA_ARGS__); \
  } while (0)
