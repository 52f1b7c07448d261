#include "dds/waiting_reader.hpp"

namespace rangesift::dds {

WaitingReader::~WaitingReader() {
  if (waitset_ > 0) dds_delete(waitset_);
  if (reader_ > 0) dds_delete(reader_);  // deletes the read condition with it
}

Status WaitingReader::open(dds_entity_t participant, dds_entity_t topic_entity, const dds_qos_t* qos,
                           const std::string& topic) {
  const dds_entity_t r = dds_create_reader(participant, topic_entity, qos, nullptr);
  if (r < 0) return fail(Errc::io, "dds: reader on \"" + topic + "\": " + dds_strretcode(r));
  reader_ = r;
  waitset_ = dds_create_waitset(participant);
  const dds_entity_t condition = dds_create_readcondition(reader_, DDS_ANY_STATE);
  if (waitset_ < 0 || condition < 0 || dds_waitset_attach(waitset_, condition, condition) < 0) {
    return fail(Errc::internal, "dds: waitset for \"" + topic + "\" refused");
  }
  return {};
}

Status WaitingReader::wait(Nanos timeout_ns) const {
  const dds_return_t w = dds_waitset_wait(waitset_, nullptr, 0, timeout_ns);
  if (w < 0) return fail(Errc::io, std::string("dds: wait: ") + dds_strretcode(w));
  return {};
}

}  // namespace rangesift::dds
