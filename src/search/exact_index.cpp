#include "search/exact_index.hpp"

#include <algorithm>
#include <cstring>

namespace rangesift::search {

using kernel::kDims;
using kernel::kTileQueries;
using kernel::kTileRows;

namespace {
constexpr std::size_t kChunkRows = 2048;  // 256 KiB packed: stays in L2 while every query tile passes over it
constexpr std::int32_t kPadNorm = 1 << 28;
constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::max();
}  // namespace

ExactIndex::ExactIndex(const std::uint8_t* rows, std::size_t n, kernel::DotKernel k)
    : kernel_(k.fn != nullptr ? k : kernel::kernel_for(kernel::Isa::scalar)), top2_(kernel::top2_update()), n_(n) {
  padded_ = (n + kTileRows - 1) / kTileRows * kTileRows;
  packed_.resize(std::max<std::size_t>(kernel::packed_bytes(n), 1));
  kernel::pack_rows(rows, n, packed_.data());
  norms_.resize(std::max<std::size_t>(padded_, 1));
  bias_.resize(std::max<std::size_t>(padded_, 1));
  for (std::size_t r = 0; r < padded_; ++r) {
    std::int32_t norm = kPadNorm, sum = 0;
    if (r < n) {
      norm = 0;
      for (std::size_t j = 0; j < kDims; ++j) {
        const std::int32_t v = rows[r * kDims + j];
        norm += v * v;
        sum += v;
      }
    }
    norms_[r] = norm;
    bias_[r] = 128 * sum;
  }
}

std::size_t ExactIndex::memory_bytes() const {
  return packed_.capacity_bytes() + norms_.capacity_bytes() + bias_.capacity_bytes() + q_.capacity_bytes() +
         qs_.capacity_bytes() + qn_.capacity_bytes() + best_d_.capacity_bytes() * 3 + dots_.capacity_bytes();
}

void ExactIndex::resize_scratch(std::size_t nq) {
  const std::size_t nqp = (nq + kTileQueries - 1) / kTileQueries * kTileQueries;
  q_.resize(nqp * kDims);
  qs_.resize(nqp * kDims);
  qn_.resize(nqp);
  best_d_.resize(nqp * kernel::kBlockRows);
  best_i_.resize(nqp * kernel::kBlockRows);
  second_d_.resize(nqp * kernel::kBlockRows);
  dots_.resize(kTileQueries * kTileRows);
}

void ExactIndex::reserve(std::size_t nq) {
  if (n_ != 0 && nq != 0) resize_scratch(nq);
}

void ExactIndex::search(const std::uint8_t* queries, std::size_t nq, Neighbour* out) {
  if (nq == 0) return;
  if (n_ == 0) {
    std::fill(out, out + nq, Neighbour{});
    return;
  }
  const std::size_t nqp = (nq + kTileQueries - 1) / kTileQueries * kTileQueries;
  resize_scratch(nq);
  std::memcpy(q_.data(), queries, nq * kDims);
  std::memset(q_.data() + nq * kDims, 0, (nqp - nq) * kDims);
  for (std::size_t i = 0; i < nqp; ++i) {
    std::int32_t norm = 0;
    for (std::size_t j = 0; j < kDims; ++j) {
      const std::uint8_t v = q_[i * kDims + j];
      norm += std::int32_t{v} * v;
      qs_[i * kDims + j] = v ^ 0x80u;
    }
    qn_[i] = norm;
  }
  std::fill(best_d_.data(), best_d_.data() + best_d_.size(), kNone);
  std::fill(best_i_.data(), best_i_.data() + best_i_.size(), -1);
  std::fill(second_d_.data(), second_d_.data() + second_d_.size(), kNone);

  kernel::TileInput in{};
  for (std::size_t c0 = 0; c0 < padded_; c0 += kChunkRows) {
    const std::size_t c1 = std::min(padded_, c0 + kChunkRows);
    if (kernel_.scan != nullptr) {
      for (std::size_t t = 0; t < nqp; t += kTileQueries) {
        const kernel::ScanInput si{qs_.data() + t * kDims,       qn_.data() + t,    packed_.data() + c0 * kDims,
                                   norms_.data() + c0,           bias_.data() + c0, static_cast<std::int32_t>(c0),
                                   static_cast<std::int32_t>(c1)};
        kernel_.scan(si, best_d_.data() + t * kernel::kBlockRows, best_i_.data() + t * kernel::kBlockRows,
                     second_d_.data() + t * kernel::kBlockRows);
      }
      continue;
    }
    for (std::size_t t = 0; t < nqp; t += kTileQueries) {
      in.queries = q_.data() + t * kDims;
      in.queries_signed = qs_.data() + t * kDims;
      std::int32_t* bd = best_d_.data() + t * kernel::kBlockRows;
      std::int32_t* bi = best_i_.data() + t * kernel::kBlockRows;
      std::int32_t* sd = second_d_.data() + t * kernel::kBlockRows;
      for (std::size_t r = c0; r < c1; r += kTileRows) {
        in.packed = packed_.data() + r * kDims;
        in.row_bias = bias_.data() + r;
        kernel_.fn(in, dots_.data());
        top2_(dots_.data(), qn_.data() + t, norms_.data() + r, static_cast<std::int32_t>(r), bd, bi, sd);
      }
    }
  }
  // Lane reduction: the global best is the smallest lane best (lowest row on ties, like a sequential scan); the
  // second is the smallest of the other lanes' bests and every lane's second.
  for (std::size_t q = 0; q < nq; ++q) {
    const std::int32_t* bd = best_d_.data() + q * kernel::kBlockRows;
    const std::int32_t* bi = best_i_.data() + q * kernel::kBlockRows;
    const std::int32_t* sd = second_d_.data() + q * kernel::kBlockRows;
    std::size_t winner = 0;
    for (std::size_t l = 1; l < kernel::kBlockRows; ++l)
      if (bd[l] < bd[winner] ||
          (bd[l] == bd[winner] && static_cast<std::uint32_t>(bi[l]) < static_cast<std::uint32_t>(bi[winner])))
        winner = l;
    std::int32_t second = kNone;
    for (std::size_t l = 0; l < kernel::kBlockRows; ++l) {
      second = std::min(second, sd[l]);
      if (l != winner) second = std::min(second, bd[l]);
    }
    Neighbour& nb = out[q];
    nb.index = bi[winner];
    nb.dist2 = static_cast<std::uint32_t>(bd[winner]);
    // Padding rows are never nearer than a real row; a second beyond them means "no second row".
    nb.second_dist2 =
        (n_ < 2 || second >= kPadNorm) ? std::numeric_limits<std::uint32_t>::max() : static_cast<std::uint32_t>(second);
  }
}

void naive_search(const std::uint8_t* rows, std::size_t n, const std::uint8_t* queries, std::size_t nq,
                  Neighbour* out) {
  for (std::size_t q = 0; q < nq; ++q) {
    Neighbour nb;
    for (std::size_t r = 0; r < n; ++r) {
      const std::uint32_t d = kernel::l2sqr_u8_scalar(queries + q * kDims, rows + r * kDims);
      if (d < nb.dist2) {
        nb.second_dist2 = nb.dist2;
        nb.dist2 = d;
        nb.index = static_cast<std::int32_t>(r);
      } else if (d < nb.second_dist2) {
        nb.second_dist2 = d;
      }
    }
    out[q] = nb;
  }
}

}  // namespace rangesift::search
