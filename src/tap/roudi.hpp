#pragma once
// What a tap needs to know about RouDi before touching iceoryx: whether it is running (without the 60 s
// blocking registration of PoshRuntime::initRuntime), and which mempools its config gives (a loan larger than
// every pool aborts the process in iceoryx 2.0, so sizes are checked against the config first).
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.hpp"

namespace rangesift::tap {

// True if a RouDi is bound to its well-known socket (/tmp/roudi): a datagram connect() succeeds only then,
// a stale socket file from a killed RouDi is refused.
bool roudi_present() noexcept;

struct Mempool {
  std::uint32_t size = 0;  // chunk size in bytes (iceoryx chunk header included)
  std::uint32_t count = 0;
};

// The mempools of a RouDi TOML config ([[segment]] / [[segment.mempool]] size, count), all segments merged.
Result<std::vector<Mempool>> read_roudi_mempools(const std::string& path);

// The chunk size iceoryx needs for a user payload of `payload_bytes` (its chunk header and alignment added).
std::uint64_t chunk_bytes_for_payload(std::uint64_t payload_bytes) noexcept;

// The largest user payload that fits the largest pool (0 if none).
std::uint64_t largest_payload(const std::vector<Mempool>& pools) noexcept;

}  // namespace rangesift::tap
