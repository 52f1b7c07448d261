#include "segment/median.hpp"

#include <array>

namespace rangesift::segment {
namespace {

// Index of the bucket holding the k-th (0-based) element, and k within that bucket.
inline int select_bucket(const std::array<std::uint32_t, 256>& hist, std::uint32_t& k) noexcept {
  for (int b = 0; b < 256; ++b) {
    if (k < hist[static_cast<std::size_t>(b)]) return b;
    k -= hist[static_cast<std::size_t>(b)];
  }
  return 255;  // unreachable when k < total
}

}  // namespace

std::optional<std::uint16_t> median_u16(std::span<const std::uint16_t> values) noexcept {
  std::array<std::uint32_t, 256> hi{};
  std::uint32_t n = 0;
  for (std::uint16_t v : values) {
    if (v == 0) continue;
    ++hi[v >> 8];
    ++n;
  }
  if (n == 0) return std::nullopt;
  std::uint32_t k = (n - 1) / 2;
  const int hb = select_bucket(hi, k);
  std::array<std::uint32_t, 256> lo{};
  for (std::uint16_t v : values) {
    if (v != 0 && (v >> 8) == hb) ++lo[v & 0xff];
  }
  const int lb = select_bucket(lo, k);
  return static_cast<std::uint16_t>((hb << 8) | lb);
}

std::optional<std::uint16_t> median_u16_labelled(const cv::Mat& roi, const cv::Mat& labels,
                                                 std::uint64_t label_mask) noexcept {
  if (roi.empty() || roi.type() != CV_16UC1 || labels.type() != CV_8UC1 || roi.size() != labels.size()) {
    return std::nullopt;
  }
  auto match = [label_mask](std::uint8_t l) { return l < 64 && ((label_mask >> l) & 1u) != 0; };
  std::array<std::uint32_t, 256> hi{};
  std::uint32_t n = 0;
  for (int y = 0; y < roi.rows; ++y) {
    const auto* v = roi.ptr<std::uint16_t>(y);
    const auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.cols; ++x) {
      if (v[x] == 0 || !match(l[x])) continue;
      ++hi[v[x] >> 8];
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  std::uint32_t k = (n - 1) / 2;
  const int hb = select_bucket(hi, k);
  std::array<std::uint32_t, 256> lo{};
  for (int y = 0; y < roi.rows; ++y) {
    const auto* v = roi.ptr<std::uint16_t>(y);
    const auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.cols; ++x) {
      if (v[x] != 0 && (v[x] >> 8) == hb && match(l[x])) ++lo[v[x] & 0xff];
    }
  }
  const int lb = select_bucket(lo, k);
  return static_cast<std::uint16_t>((hb << 8) | lb);
}

}  // namespace rangesift::segment
