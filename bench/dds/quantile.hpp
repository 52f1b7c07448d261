#pragma once
// The bench's latency quantiles: the sample at rank floor(q * (n - 1)) of sorted nanoseconds, in ms.
#include <cstddef>
#include <vector>

#include "base/clock.hpp"

namespace rangesift::bench {

inline double quantile_ms(const std::vector<Nanos>& sorted, double q) {
  return static_cast<double>(sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]) / 1e6;
}

}  // namespace rangesift::bench
