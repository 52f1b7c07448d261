#pragma once
// Nearest + second-nearest neighbour of each query descriptor: the one interface the Searcher uses, implemented
// by the exact scan and by the approximate (hnswlib) index.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

namespace rangesift::search {

struct Neighbour {
  std::int32_t index = -1;                                                 // database row, -1 if the database is empty
  std::uint32_t dist2 = std::numeric_limits<std::uint32_t>::max();         // squared L2, 0..255 scale
  std::uint32_t second_dist2 = std::numeric_limits<std::uint32_t>::max();  // second-nearest row
};

class NeighbourIndex {
 public:
  virtual ~NeighbourIndex() = default;
  // queries: nq x 128 row-major. Writes out[0..nq).
  virtual void search(const std::uint8_t* queries, std::size_t nq, Neighbour* out) = 0;
  // Start-up: sizes the per-batch scratch for batches of up to nq queries, so search() then allocates nothing.
  virtual void reserve(std::size_t nq) { (void)nq; }
  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual std::size_t memory_bytes() const = 0;
};

}  // namespace rangesift::search
