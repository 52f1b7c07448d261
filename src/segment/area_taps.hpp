#pragma once
// OpenCV's computeResizeAreaTab, shared by the float replica (AreaShrink) and the fixed-point fused shrink
// (GreyAreaShrink): each destination cell dx covers `scale` source pixels; put(dx, sx, alpha) is called for every
// source pixel sx it touches, in order, the partial ones at the cell's ends weighted by their covered fraction.
#include <algorithm>
#include <cmath>

namespace rangesift::segment {

template <class Put>
void for_each_area_tap(int ssize, int dsize, double scale, Put&& put) {
  for (int dx = 0; dx < dsize; ++dx) {
    const double fsx1 = dx * scale;
    const double fsx2 = fsx1 + scale;
    const double cell = std::min(scale, ssize - fsx1);
    int sx1 = static_cast<int>(std::ceil(fsx1));
    int sx2 = static_cast<int>(std::floor(fsx2));
    sx2 = std::min(sx2, ssize - 1);
    sx1 = std::min(sx1, sx2);
    if (sx1 - fsx1 > 1e-3) put(dx, sx1 - 1, (sx1 - fsx1) / cell);
    for (int sx = sx1; sx < sx2; ++sx) put(dx, sx, 1.0 / cell);
    if (fsx2 - sx2 > 1e-3) put(dx, sx2, std::min(std::min(fsx2 - sx2, 1.), cell) / cell);
  }
}

}  // namespace rangesift::segment
