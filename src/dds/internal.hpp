#pragma once
// Pieces the topic classes of src/dds share; Cyclone's types in the interface, so internal to src/dds.
#include <dds/dds.h>

#include <cstdint>

#include "net/protocol.hpp"

namespace rangesift::dds {

// A DDS GUID (16 bytes) folded to 64 bits with FNV-1a; never 0 (0 means "any worker" on the segments topic). The
// writer's side (dds_get_guid) and a reader's side (dds_get_matched_publication_data's key) give the same value.
[[nodiscard]] std::uint64_t fold_guid(const dds_guid_t& g) noexcept;

// The result fields of a Detection_ sample (the datagram's values; the object name is left out).
void datagram_from_detection(const void* detection_sample, net::ResultDatagram& out) noexcept;

// The segment's fields that the Segment_ and Descriptors_ samples and their C++ mirrors (SegmentSample,
// DescriptorSample) share, copied by name in either direction.
template <class From, class To>
void copy_segment_fields(const From& in, To& out) noexcept {
  out.sid = in.sid;
  out.frame_id = in.frame_id;
  out.box_x = in.box_x;
  out.box_y = in.box_y;
  out.box_w = in.box_w;
  out.box_h = in.box_h;
  out.range_mm = in.range_mm;
  out.scale = in.scale;
  out.t_capture_ns = in.t_capture_ns;
  out.flags = in.flags;
  out.worker = in.worker;
}

}  // namespace rangesift::dds
