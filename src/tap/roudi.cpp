#include "tap/roudi.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cstring>

#include "config/toml_guard.hpp"
#include "iceoryx_posh/mepoo/chunk_settings.hpp"

namespace rangesift::tap {

bool roudi_present() noexcept {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, "/tmp/roudi", sizeof(addr.sun_path) - 1);
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

Result<std::vector<Mempool>> read_roudi_mempools(const std::string& path) {
  auto parsed = config::parse_toml_file(path, "RouDi config");
  if (!parsed) return std::unexpected(parsed.error());
  const toml::table& doc = *parsed;
  std::vector<Mempool> pools;
  const auto* segments = doc["segment"].as_array();
  if (segments == nullptr) return fail(Errc::bad_input, path + ": no [[segment]] table");
  for (const auto& seg : *segments) {
    const auto* t = seg.as_table();
    const auto* mempools = t ? (*t)["mempool"].as_array() : nullptr;
    if (mempools == nullptr) return fail(Errc::bad_input, path + ": [[segment]] without [[segment.mempool]]");
    for (const auto& mp : *mempools) {
      const auto* m = mp.as_table();
      const auto size = m ? (*m)["size"].value<std::int64_t>() : std::nullopt;
      const auto count = m ? (*m)["count"].value<std::int64_t>() : std::nullopt;
      if (!size || !count || *size <= 0 || *count <= 0 || *size > 0xffffffffLL || *count > 0xffffffffLL) {
        return fail(Errc::bad_input, path + ": mempool entry needs positive integer size and count");
      }
      pools.push_back({static_cast<std::uint32_t>(*size), static_cast<std::uint32_t>(*count)});
    }
  }
  return pools;
}

bool is_roudi_process(int pid) noexcept {
  // Only async-signal-safe calls: this runs in signal handlers.
  char path[32] = "/proc/";
  int n = 6;
  char digits[12];
  int d = 0;
  if (pid <= 0) return false;
  for (int v = pid; v > 0 && d < 11; v /= 10) digits[d++] = static_cast<char>('0' + v % 10);
  while (d > 0) path[n++] = digits[--d];
  const char suffix[] = "/comm";
  for (char c : suffix) path[n++] = c;
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char comm[32] = {};
  const auto got = ::read(fd, comm, sizeof comm - 1);
  ::close(fd);
  return got >= 9 && std::strncmp(comm, "iox-roudi", 9) == 0;
}

std::uint64_t chunk_bytes_for_payload(std::uint64_t payload_bytes) noexcept {
  if (payload_bytes > 0xffffffffull) return ~0ull;
  auto settings = iox::mepoo::ChunkSettings::create(static_cast<std::uint32_t>(payload_bytes), 8);
  if (settings.has_error()) return ~0ull;
  return settings.value().requiredChunkSize();
}

std::uint64_t largest_payload(const std::vector<Mempool>& pools) noexcept {
  std::uint32_t largest = 0;
  for (const auto& p : pools) largest = std::max(largest, p.size);
  // iceoryx rounds pool sizes; search the exact payload bound instead of guessing the header size.
  std::uint64_t lo = 0, hi = largest;
  while (lo < hi) {
    const std::uint64_t mid = (lo + hi + 1) / 2;
    if (chunk_bytes_for_payload(mid) <= largest)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

}  // namespace rangesift::tap
