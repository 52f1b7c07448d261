#pragma once
// Between processes through iceoryx shared memory (zero copy): the producer loans a chunk, writes the frame
// into it and publishes; a subscriber reads the frame in place. Subscriber queue of 2, discard-oldest: the
// same freshest-frame semantics as the in-process ring. Build only with RANGESIFT_WITH_ICEORYX.
#include <memory>
#include <string>

#include "bench/transport/link.hpp"

namespace rangesift::bench {

// Once per process, before any iceoryx object.
void iox_init_runtime(const std::string& name);

std::unique_ptr<Inbox> make_iox_inbox(const std::string& topic);

class IoxPublisher : public Outbox {
 public:
  // Subscribers matched so far (connection goes through RouDi's discovery, asynchronously).
  [[nodiscard]] virtual bool has_subscribers() const = 0;
};
std::unique_ptr<IoxPublisher> make_iox_outbox(const std::string& topic);

}  // namespace rangesift::bench
