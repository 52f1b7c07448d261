#pragma once
// One helper wraps every POSIX call that reports failure through errno: the call's name and subject go
// into the Error, so a log line says "open(/dev/video0): No such file or directory" without extra code.
#include <cerrno>
#include <string>
#include <string_view>
#include <type_traits>

#include "base/error.hpp"

namespace rangesift {

// Calls fn() until it does not fail with EINTR; returns its value, or an Error if it returned `failure`
// (-1 by default). `what` names the call and its subject.
template <class Fn, class R = std::invoke_result_t<Fn>>
Result<R> posix_call(std::string_view what, Fn&& fn, R failure = R(-1)) {
  for (;;) {
    R r = fn();
    if (r != failure) return r;
    if (errno == EINTR) continue;
    return fail(Errc::io, std::string(what), errno);
  }
}

}  // namespace rangesift
