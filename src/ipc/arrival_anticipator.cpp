#include "ipc/arrival_anticipator.hpp"

namespace rangesift::ipc {

void ArrivalAnticipator::on_arrival(Nanos now) noexcept {
  if (window_ <= 0) return;
  if (last_ == 0 || now <= last_) {
    last_ = now;
    return;
  }
  const Nanos interval = now - last_;
  last_ = now;
  if (period_ == 0) {
    period_ = interval;
    return;
  }
  if (interval > period_ / 2 && interval < period_ + period_ / 2) {
    period_ += (interval - period_) / 8;  // smooth out jitter; the window absorbs the rest
    outliers_ = 0;
  } else if (++outliers_ >= 4) {
    period_ = interval;  // a new frame rate (or a camera restarted at another one)
    outliers_ = 0;
  }
}

Nanos ArrivalAnticipator::spin_from(Nanos now) const noexcept {
  if (window_ <= 0 || period_ == 0) return kNever;
  Nanos next = last_ + period_;
  if (now >= next + window_) next += ((now - next - window_) / period_ + 1) * period_;  // skipped frames
  return next - window_;
}

}  // namespace rangesift::ipc
