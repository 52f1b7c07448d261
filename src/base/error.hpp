#pragma once
// Error values that cross module boundaries: what failed, on which value, and errno where relevant.
#include <string>
#include <string_view>
#include <utility>

#include "base/expected.hpp"

namespace rangesift {

enum class Errc {
  invalid_argument,  // a caller passed something out of range
  bad_input,         // a file, frame or datagram is malformed
  not_found,
  io,  // a system call failed (errno set)
  unsupported,
  exhausted,  // a pool or queue is out of room
  timeout,
  busy,
  internal,
};

std::string_view to_string(Errc code) noexcept;

class Error {
 public:
  Error(Errc code, std::string what, int errnum = 0) : code_(code), what_(std::move(what)), errnum_(errnum) {}

  [[nodiscard]] Errc code() const noexcept { return code_; }
  [[nodiscard]] const std::string& what() const noexcept { return what_; }
  [[nodiscard]] int errnum() const noexcept { return errnum_; }

  // "what: strerror(errno)" — the line a user sees.
  [[nodiscard]] std::string message() const;

  // Prefix context, e.g. the file name: `err.context("objects.rsdb")` -> "objects.rsdb: <what>".
  [[nodiscard]] Error context(std::string_view prefix) const&;
  [[nodiscard]] Error context(std::string_view prefix) &&;

 private:
  Errc code_;
  std::string what_;
  int errnum_;
};

template <class T>
using Result = std::expected<T, Error>;
using Status = std::expected<void, Error>;

inline std::unexpected<Error> fail(Errc code, std::string what, int errnum = 0) {
  return std::unexpected<Error>(Error(code, std::move(what), errnum));
}

}  // namespace rangesift
