#include "usb/usb_reset_camera.hpp"

namespace rangesift::camera::usb {

Status UsbResetCamera::recover(RecoveryStep step) {
  if (step != RecoveryStep::usb_reset) return inner_.recover(step);
  (void)inner_.stop();
  if (auto st = manager_.reset(match_); !st) return std::unexpected(st.error().context(std::string(name())));
  ++resets_;
  return inner_.recover(RecoveryStep::reopen);
}

Stats UsbResetCamera::stats() const {
  Stats s = inner_.stats();
  s.recoveries += resets_;
  return s;
}

}  // namespace rangesift::camera::usb
