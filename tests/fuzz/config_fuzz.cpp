// libFuzzer target: the configuration parser and validator on arbitrary text. Bad input must come back as an
// Error with a message, never a crash, hang or sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto cfg = rangesift::config::load_text(text, "fuzz.toml", "/nonexistent", nullptr);
  if (!cfg && cfg.error().message().empty()) __builtin_trap();  // every refusal says why
  return 0;
}
