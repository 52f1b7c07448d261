#pragma once
// One hop of the benchmark pipeline, whatever carries it. A component receives whole messages from an Inbox and
// sends whole messages through an Outbox; it never knows whether a ring, a socket or shared memory is underneath,
// so every transport runs the identical producer/blur/receiver code.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "base/clock.hpp"

namespace rangesift::bench {

class Inbox {
 public:
  virtual ~Inbox() = default;
  // The next whole message (kMessageBytes), or nullptr when none arrived within timeout_ns. Valid until release().
  virtual const std::byte* receive(Nanos timeout_ns) = 0;
  virtual void release() = 0;
};

class Outbox {
 public:
  virtual ~Outbox() = default;
  // A writable message buffer (kMessageBytes), or nullptr when the transport has none free (counted as a drop).
  virtual std::byte* loan() = 0;
  // Sends the loaned buffer. Returns how many of the outbox's destinations did not get it (dropped here).
  virtual std::uint32_t send() = 0;
};

}  // namespace rangesift::bench
