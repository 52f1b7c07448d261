#pragma once
// CRC-32C (Castagnoli), the checksum of every recording chunk. Hardware CRC32 instructions where the CPU has
// them (SSE4.2, ARMv8 CRC), slicing-by-8 tables otherwise; both give identical values.
#include <cstddef>
#include <cstdint>
#include <span>

namespace rangesift::record {

// Continues a running CRC: crc32c(b, crc32c(a)) == crc32c(a ++ b). Start with 0.
std::uint32_t crc32c(std::span<const std::byte> data, std::uint32_t crc = 0) noexcept;
// The portable table path alone (exposed so tests can check it against the hardware path).
std::uint32_t crc32c_portable(std::span<const std::byte> data, std::uint32_t crc = 0) noexcept;

}  // namespace rangesift::record
