#pragma once
// What SIFT produces, shared by the Sifter, the database and the Searcher.
// Caller-owned and reusable: clear() keeps capacity so a warmed-up pipeline
// does not allocate per frame.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rangesift::sift {

inline constexpr std::size_t kDescriptorBytes = 128;  // 4x4x8 histogram, uint8 as min(255, 512 v)

struct Keypoint {
  float x = 0;         // column, in input-image pixels
  float y = 0;         // row, in input-image pixels
  float sigma = 0;     // scale, in input-image pixels
  float angle = 0;     // orientation, radians in [0, 2pi)
  float response = 0;  // |DoG| at the refined extremum
  std::int16_t octave = 0;
  std::int16_t layer = 0;
};

struct Features {
  std::vector<Keypoint> keypoints;
  std::vector<std::uint8_t> descriptors;  // keypoints.size() * kDescriptorBytes, row-major

  [[nodiscard]] std::size_t size() const noexcept { return keypoints.size(); }
  [[nodiscard]] std::span<const std::uint8_t> descriptor(std::size_t i) const noexcept {
    return {descriptors.data() + i * kDescriptorBytes, kDescriptorBytes};
  }
  void clear() noexcept {
    keypoints.clear();
    descriptors.clear();
  }
};

}  // namespace rangesift::sift
