#pragma once
// Start-up reservations that are resident at once. reserve() alone only maps address space: the pages would then be
// faulted in piecemeal mid-run, the first time a larger segment than any before uses them, which looks like a leak
// in the RSS (the overload test's "memory flat") and hides an undersized board until the worst frame arrives.
// Touching them at start-up makes the footprint the one the daemon reports there, and flat afterwards.
#include <cstddef>
#include <vector>

namespace rangesift {

// `v` can hold `n` elements without allocating, and that storage is written once (resident).
template <class T>
void reserve_resident(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  const std::size_t kept = v.size();
  v.reserve(n);
  v.resize(n);  // value-initialises: every page written
  v.resize(kept);
}

}  // namespace rangesift
