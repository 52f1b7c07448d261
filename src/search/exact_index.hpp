#pragma once
// Exact nearest-neighbour scan over uint8 descriptors: dist^2 = |q|^2 + |d|^2 - 2 q.d with precomputed norms, the
// dot products from the runtime-chosen SIMD kernel (kernels.hpp). Queries are processed in tiles of 8 against
// database chunks that fit in L2, so the database streams through the cache once per query batch and the scan is
// compute-bound. Allocation-free once warmed up to the largest batch.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "search/aligned_buffer.hpp"
#include "search/kernels.hpp"
#include "search/neighbour_index.hpp"

namespace rangesift::search {

class ExactIndex final : public NeighbourIndex {
 public:
  // Copies `rows` (n x 128) into the kernels' packed layout.
  ExactIndex(const std::uint8_t* rows, std::size_t n, kernel::DotKernel k = kernel::best_kernel());

  void search(const std::uint8_t* queries, std::size_t nq, Neighbour* out) override;
  void reserve(std::size_t nq) override;
  [[nodiscard]] std::string_view name() const override { return kernel::to_string(kernel_.isa); }
  [[nodiscard]] std::size_t memory_bytes() const override;
  [[nodiscard]] const kernel::DotKernel& dot_kernel() const noexcept { return kernel_; }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }

 private:
  void resize_scratch(std::size_t nq);

  kernel::DotKernel kernel_;
  kernel::Top2Fn top2_;
  std::size_t n_ = 0;
  std::size_t padded_ = 0;
  AlignedBuffer<std::uint8_t> packed_;
  AlignedBuffer<std::int32_t> norms_;  // padding rows: huge, so they never win
  AlignedBuffer<std::int32_t> bias_;   // 128 * row sum
  // Per-batch scratch, grow-only.
  AlignedBuffer<std::uint8_t> q_;
  AlignedBuffer<std::uint8_t> qs_;
  AlignedBuffer<std::int32_t> qn_;
  AlignedBuffer<std::int32_t> best_d_, best_i_, second_d_;
  AlignedBuffer<std::int32_t> dots_;
};

// The plain reference: one query at a time, every row, scalar arithmetic (tests compare against it).
void naive_search(const std::uint8_t* rows, std::size_t n, const std::uint8_t* queries, std::size_t nq, Neighbour* out);

}  // namespace rangesift::search
