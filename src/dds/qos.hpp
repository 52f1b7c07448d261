#pragma once
// QoS of rangesift's topics, one place (docs/dds.md lists them). dds_qos_t is Cyclone's; this header needs it.
#include <dds/dds.h>

#include <memory>

namespace rangesift::dds {

struct QosDeleter {
  void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

// Results: reliable, keep-last `depth`, volatile, XCDR1 (the encoding ROS 2's Cyclone middleware reads).
Qos results_qos(int depth);
// Segments: best-effort, keep-last `depth` (freshest wins), volatile, XCDR1.
Qos segments_qos(int depth);

}  // namespace rangesift::dds
