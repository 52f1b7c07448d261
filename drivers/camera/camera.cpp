#include "camera/camera.hpp"

namespace rangesift::camera {

std::string_view to_string(RecoveryStep step) noexcept {
  switch (step) {
    case RecoveryStep::requeue:
      return "requeue";
    case RecoveryStep::restart_stream:
      return "restart stream";
    case RecoveryStep::reopen:
      return "reopen";
    case RecoveryStep::usb_reset:
      return "USB reset";
  }
  return "unknown";
}

}  // namespace rangesift::camera
