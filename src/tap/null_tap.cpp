// Built without iceoryx: the daemon gets the no-op sink.
#include "base/log.hpp"
#include "tap/iceoryx_tap.hpp"

namespace rangesift::tap {

std::unique_ptr<TapSink> make_tap_sink(const TapOptions&, bool enabled) {
  if (enabled) RS_LOG(notice, "tap", "built without iceoryx: taps are off");
  return std::make_unique<TapSink>();
}

bool is_roudi_process(int) noexcept { return false; }

}  // namespace rangesift::tap
