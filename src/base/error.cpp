#include "base/error.hpp"

#include <cstring>

namespace rangesift {

std::string_view to_string(Errc code) noexcept {
  switch (code) {
    case Errc::invalid_argument:
      return "invalid argument";
    case Errc::bad_input:
      return "bad input";
    case Errc::not_found:
      return "not found";
    case Errc::io:
      return "I/O error";
    case Errc::unsupported:
      return "unsupported";
    case Errc::exhausted:
      return "exhausted";
    case Errc::timeout:
      return "timeout";
    case Errc::busy:
      return "busy";
    case Errc::internal:
      return "internal error";
  }
  return "unknown error";
}

std::string Error::message() const {
  if (errnum_ == 0) return what_;
  char buf[128];
  // GNU strerror_r returns the message pointer (which may or may not be buf).
  const char* text = strerror_r(errnum_, buf, sizeof buf);
  return what_ + ": " + text;
}

Error Error::context(std::string_view prefix) const& {
  return Error(code_, std::string(prefix) + ": " + what_, errnum_);
}

Error Error::context(std::string_view prefix) && {
  what_.insert(0, std::string(prefix) + ": ");
  return std::move(*this);
}

}  // namespace rangesift
