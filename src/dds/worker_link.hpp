#pragma once
// The daemon's side of the remote workers (`rangesift worker`, docs/dds.md "Off-loading"): segments out on
// kSegmentsTopic (SIFT + search workers) or descriptors out on kDescriptorsTopic (searchers), addressed to one
// worker each, results in from that role's results topic (kWorkerResultsTopic, kSearchResultsTopic), and which
// workers are live.
// A worker is known by its results writer: discovered by DDS, live while that writer's liveliness holds (manual,
// asserted by the worker's loop, lease kWorkerLeaseNs), gone when it is deleted or its lease runs out (killed,
// frozen, hung, link down).
#include <cstdint>
#include <memory>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "dds/descriptors.hpp"
#include "dds/detections.hpp"
#include "dds/participant.hpp"
#include "dds/segments.hpp"
#include "net/protocol.hpp"

namespace rangesift::dds {

// What the remote side runs: SIFT + search on segments, or search only on descriptors. Each role has its own
// results topic, so the workers one link sees are all of its role.
enum class WorkerRole : std::uint8_t { sifter, searcher };

class WorkerLink {
 public:
  static Result<WorkerLink> open(std::shared_ptr<Participant> participant, WorkerRole role = WorkerRole::sifter);
  WorkerLink(WorkerLink&&) noexcept;
  WorkerLink& operator=(WorkerLink&&) noexcept;
  ~WorkerLink();

  // Replaces `out` with the ids (DetectionWriter::endpoint_id()) of the workers whose liveliness holds now, in a
  // stable order. Allocates nothing once `out` and the link's table have seen that many workers.
  void live_workers(std::vector<std::uint64_t>& out);
  // Best-effort, never blocks; `s.worker` names the addressed worker. A sample of the other role's kind is refused
  // (Errc::invalid_argument).
  Status send(const SegmentSample& s);
  Status send(const DescriptorSample& s);
  [[nodiscard]] WorkerRole role() const noexcept;
  // Waits up to `timeout_ns` (0 = not at all), then appends to `out` every worker result that arrived, with the
  // object's name in the worker's database (the board's may not hold that object).
  Status take(std::vector<Detection>& out, Nanos timeout_ns);

 private:
  struct Impl;
  explicit WorkerLink(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::dds
