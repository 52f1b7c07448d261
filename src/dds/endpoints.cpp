#include "dds/endpoints.hpp"

namespace rangesift::dds {

Result<dds_entity_t> make_topic(const Participant& participant, const dds_topic_descriptor_t& type,
                                const std::string& topic) {
  const dds_entity_t t = dds_create_topic(participant.handle(), &type, topic.c_str(), nullptr, nullptr);
  if (t < 0) return fail(Errc::invalid_argument, "dds: topic \"" + topic + "\": " + dds_strretcode(t));
  return t;
}

WriterEndpoint::~WriterEndpoint() {
  if (writer_ > 0) dds_delete(writer_);
}

Status WriterEndpoint::open(std::shared_ptr<Participant> participant, const dds_topic_descriptor_t& type,
                            const std::string& topic, const dds_qos_t* qos) {
  auto t = make_topic(*participant, type, topic);
  if (!t) return std::unexpected(t.error());
  participant_ = std::move(participant);
  topic_ = *t;
  const dds_entity_t w = dds_create_writer(participant_->handle(), topic_, qos, nullptr);
  if (w < 0) return fail(Errc::io, "dds: writer on \"" + topic + "\": " + dds_strretcode(w));
  writer_ = w;
  return {};
}

std::size_t WriterEndpoint::matched_readers() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

Status ReaderEndpoint::open(std::shared_ptr<Participant> participant, const dds_topic_descriptor_t& type,
                            const std::string& topic, const dds_qos_t* qos) {
  auto t = make_topic(*participant, type, topic);
  if (!t) return std::unexpected(t.error());
  participant_ = std::move(participant);
  return reader_.open(participant_->handle(), *t, qos, topic);
}

std::size_t ReaderEndpoint::matched_writers() const {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader_.reader(), &st) < 0) return 0;
  return st.current_count;
}

}  // namespace rangesift::dds
