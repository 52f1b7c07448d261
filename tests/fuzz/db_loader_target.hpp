#pragma once
// The database loader's fuzz body, shared by the libFuzzer target and the corpus replay test.
#include <cstddef>
#include <cstdint>

namespace rangesift::fuzz {

// Loads `data` as a database image (with and without the checksum check) and, when it is accepted, reads every
// field and array the Database hands out so out-of-bounds access shows under ASan.
// Returns true if accepted with the checksum checked (what Database::open does).
bool load_database(const std::uint8_t* data, std::size_t size);

}  // namespace rangesift::fuzz
