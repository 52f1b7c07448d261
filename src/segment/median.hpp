#pragma once
// Median of 16-bit values without sorting: two 256-bucket histogram passes (high byte, then low byte inside the
// median's high-byte bucket). O(n), 2 KiB of counters on the stack, no allocation.
#include <cstdint>
#include <optional>
#include <span>

#include <opencv2/core/mat.hpp>

namespace rangesift::segment {

// Lower median (element (n-1)/2 in sorted order) of `values`; values equal to 0 are skipped (0 = "no return").
// Returns nullopt when no non-zero value is present.
std::optional<std::uint16_t> median_u16(std::span<const std::uint16_t> values) noexcept;

// Lower median of the non-zero CV_16UC1 pixels of `roi` whose `labels` pixel (CV_8UC1, same size) has bit set in
// `label_mask` (label 0..63; labels >= 64 never match). Returns nullopt when nothing matches or the types are wrong.
std::optional<std::uint16_t> median_u16_labelled(const cv::Mat& roi, const cv::Mat& labels,
                                                 std::uint64_t label_mask) noexcept;

}  // namespace rangesift::segment
