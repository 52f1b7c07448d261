#include "base/log.hpp"

#include <unistd.h>

#include <array>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace rangesift::log {
namespace {

constexpr std::array<std::string_view, 8> kNames{"emerg", "alert", "crit", "err", "warning", "notice", "info", "debug"};

bool parse_level(std::string_view name, Level& out) noexcept {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (name == kNames[i]) {
      out = static_cast<Level>(i);
      return true;
    }
  }
  if (name == "error") {
    out = Level::err;
    return true;
  }
  if (name == "warn") {
    out = Level::warning;
    return true;
  }
  return false;
}

const std::string& env_spec() {
  // Initialised once, thread-safe (magic static); never modified afterwards.
  static const std::string spec = [] {
    // Read once under the magic-static guard, before other threads could call setenv.
    const char* v = std::getenv("RANGESIFT_LOG");  // NOLINT(concurrency-mt-unsafe)
    return std::string(v ? v : "");
  }();
  return spec;
}

}  // namespace

Level level_for(std::string_view spec, std::string_view category) noexcept {
  Level level = Level::info;
  while (!spec.empty()) {
    const auto comma = spec.find(',');
    std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    const auto eq = item.find('=');
    Level parsed{};
    if (eq == std::string_view::npos) {
      if (parse_level(item, parsed)) level = parsed;
    } else if (item.substr(0, eq) == category && parse_level(item.substr(eq + 1), parsed)) {
      return parsed;  // a category entry wins over the default wherever it stands
    }
  }
  return level;
}

bool enabled(Level level, std::string_view category) noexcept {
  return static_cast<int>(level) <= static_cast<int>(level_for(env_spec(), category));
}

void write(Level level, std::string_view category, const char* fmt, ...) noexcept {
  char line[1024];
  int n = std::snprintf(line, sizeof line, "<%d>%.*s: ", static_cast<int>(level), static_cast<int>(category.size()),
                        category.data());
  if (n < 0) return;
  std::va_list args;
  va_start(args, fmt);
  const int m = std::vsnprintf(line + n, sizeof line - static_cast<std::size_t>(n), fmt, args);
  va_end(args);
  std::size_t len = static_cast<std::size_t>(n) + (m > 0 ? static_cast<std::size_t>(m) : 0);
  if (len > sizeof line - 2) len = sizeof line - 2;  // truncated: still one whole line
  line[len++] = '\n';
  // A single write keeps the line whole; a short write on a pipe is not worth a retry loop for logs.
  [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, line, len);
}

bool RateLimit::allow(Nanos now) noexcept {
  if (window_start_ < 0 || now - window_start_ >= period_) {
    window_start_ = now;
    in_window_ = 0;
  }
  if (in_window_ < burst_) {
    ++in_window_;
    suppressed_last_ = suppressed_now_;
    suppressed_now_ = 0;
    return true;
  }
  ++suppressed_now_;
  return false;
}

}  // namespace rangesift::log
