#pragma once
// Pieces the topic classes of src/dds share; Cyclone's types in the interface, so internal to src/dds.
#include <dds/dds.h>

#include <cstdint>

#include "dds/segment_fields.hpp"
#include "net/protocol.hpp"

namespace rangesift::dds {

// A DDS GUID (16 bytes) folded to 64 bits with FNV-1a; never 0 (0 means "any worker" on the segments topic). The
// writer's side (dds_get_guid) and a reader's side (dds_get_matched_publication_data's key) give the same value.
[[nodiscard]] std::uint64_t fold_guid(const dds_guid_t& g) noexcept;

// The result fields of a Detection_ sample (the datagram's values; the object name is left out).
void datagram_from_detection(const void* detection_sample, net::ResultDatagram& out) noexcept;

// A Segment_/Descriptors_ sample's fields and their C++ mirror's, in either direction: the segment's own and the
// addressed worker.
template <class From, class To>
void copy_sample_fields(const From& in, To& out) noexcept {
  copy_segment_fields(in, out);
  out.worker = in.worker;
}

}  // namespace rangesift::dds
