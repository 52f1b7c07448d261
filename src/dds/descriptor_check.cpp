// The descriptor sample's size check: plain arithmetic, so every build has it (with or without Cyclone DDS).
#include <string>

#include "dds/descriptors.hpp"

namespace rangesift::dds {

std::string descriptor_sample_problem(std::uint32_t count, std::size_t descriptor_bytes, std::size_t xy_floats) {
  if (count > kMaxDescriptorCount)
    return std::to_string(count) + " descriptors, more than " + std::to_string(kMaxDescriptorCount);
  if (descriptor_bytes != std::size_t{count} * kDescriptorBytes)
    return std::to_string(descriptor_bytes) + " descriptor bytes for " + std::to_string(count) + " descriptors";
  if (xy_floats != std::size_t{count} * 2)
    return std::to_string(xy_floats) + " position floats for " + std::to_string(count) + " keypoints";
  return {};
}

}  // namespace rangesift::dds
