#include "dds/participant.hpp"

#include <dds/dds.h>

namespace rangesift::dds {
bool available() noexcept { return true; }

Result<std::shared_ptr<Participant>> Participant::open(const config::DdsSection& s) {
  const auto id = static_cast<dds_domainid_t>(s.domain_id);
  const std::string xml = cyclone_xml(s);
  dds_entity_t domain = 0;
  if (!xml.empty()) {
    // An explicit configuration for this domain: the process environment (CYCLONEDDS_URI) does not apply.
    domain = dds_create_domain(id, xml.c_str());
    if (domain < 0) {
      return fail(Errc::invalid_argument, "dds: domain " + std::to_string(s.domain_id) + " with configuration \"" +
                                              xml + "\": " + dds_strretcode(domain));
    }
  }
  const dds_entity_t p = dds_create_participant(id, nullptr, nullptr);
  if (p < 0) {
    if (domain > 0) dds_delete(domain);
    return fail(Errc::io, "dds: participant on domain " + std::to_string(s.domain_id) + ": " + dds_strretcode(p));
  }
  return std::shared_ptr<Participant>(new Participant(domain, p, s.domain_id));
}

Participant::~Participant() { dds_delete(domain_ > 0 ? domain_ : participant_); }

}  // namespace rangesift::dds
