#pragma once
// One row of BGR -> grey, SIMD (see grey_simd.cpp), with OpenCV 4.x's weights: bit-exact with cv::cvtColor.
#include <cstddef>
#include <cstdint>

namespace rangesift::segment {

inline constexpr int kGreyB = 3735, kGreyG = 19235, kGreyR = 9798, kGreyShift = 15;  // OpenCV's BY15/GY15/RY15

constexpr std::uint8_t grey_of(int b, int g, int r) noexcept {
  return static_cast<std::uint8_t>((b * kGreyB + g * kGreyG + r * kGreyR + (1 << (kGreyShift - 1))) >> kGreyShift);
}

void bgr_to_grey_row(const std::uint8_t* bgr, std::uint8_t* grey, std::size_t width);

}  // namespace rangesift::segment
