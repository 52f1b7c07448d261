#pragma once
// One DDS domain participant on the configured interfaces (Cyclone DDS). Writers and readers of a process share
// it: Cyclone allows one configuration per domain id and process.
#include <cstdint>
#include <memory>
#include <string>

#include "base/error.hpp"
#include "config/config.hpp"

namespace rangesift::dds {

// Built with Cyclone DDS (RANGESIFT_WITH_DDS). Without it every open() fails with Errc::unsupported.
[[nodiscard]] bool available() noexcept;

// The Cyclone XML configuration for `s`: `s.xml` verbatim if set, otherwise discovery and data confined to
// `s.interfaces` (empty = Cyclone's own choice of interface). docs/dds.md shows the result.
[[nodiscard]] std::string cyclone_xml(const config::DdsSection& s);

class Participant {
 public:
  static Result<std::shared_ptr<Participant>> open(const config::DdsSection& s);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // The Cyclone entity handles (dds_entity_t), for the topic classes.
  [[nodiscard]] std::int32_t handle() const noexcept { return participant_; }
  [[nodiscard]] int domain_id() const noexcept { return domain_id_; }

 private:
  Participant(std::int32_t domain, std::int32_t participant, int domain_id) noexcept
      : domain_(domain), participant_(participant), domain_id_(domain_id) {}
  std::int32_t domain_;
  std::int32_t participant_;
  int domain_id_;
};

}  // namespace rangesift::dds
