#pragma once
// XXH64 (Yann Collet's xxHash, 64-bit variant), written from its public specification: fast enough to check a
// 1 M-descriptor database (~150 MB) on every open, and a well-known function others can recompute.
#include <cstddef>
#include <cstdint>

namespace rangesift::db {

std::uint64_t xxh64(const void* data, std::size_t bytes, std::uint64_t seed = 0) noexcept;

// The .rsdb checksum: every byte of the file except the 8-byte checksum field at format::kChecksumOffset.
std::uint64_t file_checksum(const std::uint8_t* file, std::size_t bytes) noexcept;

}  // namespace rangesift::db
