#include "camera/timestamp_mapper.hpp"

#include <algorithm>

namespace rangesift::camera {

Nanos TimestampMapper::map(Nanos camera_ns, Nanos dequeue_mono_ns) noexcept {
  const Nanos sample = dequeue_mono_ns - camera_ns;
  if (valid_ && camera_ns < last_camera_) valid_ = false;  // camera clock reset: start a new epoch
  if (!valid_) {
    offset_ = sample;
    valid_ = true;
  } else {
    const Nanos elapsed = std::max<Nanos>(dequeue_mono_ns - last_mono_, 0);
    const Nanos creep = static_cast<Nanos>(static_cast<double>(elapsed) * drift_ppm_ * 1e-6);
    offset_ = std::min(offset_ + creep, sample);
  }
  last_camera_ = camera_ns;
  last_mono_ = dequeue_mono_ns;
  return camera_ns + offset_;
}

}  // namespace rangesift::camera
