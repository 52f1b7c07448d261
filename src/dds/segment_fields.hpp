#pragma once
// The segment's own fields (sid, frame id, box, range, scale, capture time, flags): the Segment_ and Descriptors_
// samples, their C++ mirrors (SegmentSample, DescriptorSample) and the result datagram all carry them under the
// same names, so one copy by name serves every pair of them.

namespace rangesift::dds {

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
}

}  // namespace rangesift::dds
