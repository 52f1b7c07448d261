// libFuzzer entry for the .rsdb loader: `fuzz_db_loader -max_total_time=60 corpus/`.
#include <cstddef>
#include <cstdint>

#include "db_loader_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rangesift::fuzz::load_database(data, size);
  return 0;
}
