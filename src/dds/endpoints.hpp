#pragma once
// The DDS entities each topic class of ours holds, internal to src/dds: a topic of one idlc type, a writer deleted
// with its holder, a waiting reader. Each keeps the participant, so that the participant outlives its entities.
#include <dds/dds.h>

#include <cstddef>
#include <memory>
#include <string>

#include "base/error.hpp"
#include "dds/participant.hpp"
#include "dds/waiting_reader.hpp"

namespace rangesift::dds {

// The topic `topic` of idlc's type `type` on the participant; errors name the topic.
Result<dds_entity_t> make_topic(const Participant& participant, const dds_topic_descriptor_t& type,
                                const std::string& topic);

class WriterEndpoint {
 public:
  WriterEndpoint() = default;
  WriterEndpoint(const WriterEndpoint&) = delete;
  WriterEndpoint& operator=(const WriterEndpoint&) = delete;
  ~WriterEndpoint();

  Status open(std::shared_ptr<Participant> participant, const dds_topic_descriptor_t& type, const std::string& topic,
              const dds_qos_t* qos);
  [[nodiscard]] dds_entity_t writer() const noexcept { return writer_; }
  [[nodiscard]] dds_entity_t topic() const noexcept { return topic_; }
  [[nodiscard]] std::size_t matched_readers() const;

 private:
  std::shared_ptr<Participant> participant_;
  dds_entity_t topic_ = 0, writer_ = 0;
};

class ReaderEndpoint {
 public:
  Status open(std::shared_ptr<Participant> participant, const dds_topic_descriptor_t& type, const std::string& topic,
              const dds_qos_t* qos);
  [[nodiscard]] WaitingReader& reader() noexcept { return reader_; }
  [[nodiscard]] const WaitingReader& reader() const noexcept { return reader_; }
  [[nodiscard]] std::size_t matched_writers() const;

 private:
  std::shared_ptr<Participant> participant_;  // declared first: destroyed after the reader
  WaitingReader reader_;
};

}  // namespace rangesift::dds
