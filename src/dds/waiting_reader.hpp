#pragma once
// What every topic reader of ours is: a DDS reader with a waitset on "any sample", waited on with a timeout, then
// drained in loaned batches. Internal to src/dds (Cyclone's types in the interface).
#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <string>

#include "base/clock.hpp"
#include "base/error.hpp"

namespace rangesift::dds {

class WaitingReader {
 public:
  WaitingReader() = default;
  WaitingReader(const WaitingReader&) = delete;
  WaitingReader& operator=(const WaitingReader&) = delete;
  ~WaitingReader();

  // Creates the reader on `topic_entity` and its waitset; errors name `topic`.
  Status open(dds_entity_t participant, dds_entity_t topic_entity, const dds_qos_t* qos, const std::string& topic);
  [[nodiscard]] dds_entity_t reader() const noexcept { return reader_; }

  // Waits up to timeout_ns for samples, then calls visit(const void* sample) for every valid one, kBatch at a time.
  template <std::size_t kBatch, class Visit>
  Status take(Nanos timeout_ns, Visit&& visit) {
    if (auto st = wait(timeout_ns); !st) return st;
    std::array<void*, kBatch> samples{};
    std::array<dds_sample_info_t, kBatch> infos{};
    for (;;) {
      samples[0] = nullptr;  // loaned samples
      const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), kBatch, kBatch);
      if (n < 0) return fail(Errc::io, std::string("dds: take: ") + dds_strretcode(n));
      for (dds_return_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (infos[k].valid_data) visit(static_cast<const void*>(samples[k]));
      }
      if (n > 0) dds_return_loan(reader_, samples.data(), n);
      if (static_cast<std::size_t>(n) < kBatch) return {};
    }
  }

 private:
  Status wait(Nanos timeout_ns) const;

  dds_entity_t reader_ = 0, waitset_ = 0;
};

}  // namespace rangesift::dds
