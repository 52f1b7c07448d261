#include "dds/worker_link.hpp"

#include <algorithm>
#include <array>
#include <mutex>
#include <optional>

#include "Detection.h"  // idlc output (build tree)
#include "dds/detections.hpp"
#include "dds/internal.hpp"
#include "dds/qos.hpp"
#include "dds/waiting_reader.hpp"

namespace rangesift::dds {
namespace {

// One remote results writer as the liveliness listener saw it; `id` resolved lazily outside the listener (asking
// Cyclone for a match's data from inside its own listener callback is not safe).
struct Peer {
  dds_instance_handle_t handle = 0;
  std::uint64_t id = 0;
  bool alive = false;
};
constexpr std::size_t kMaxPeers = 64;

}  // namespace

struct WorkerLink::Impl {
  std::shared_ptr<Participant> participant;  // outlives the entities below
  WorkerRole role = WorkerRole::sifter;
  std::optional<SegmentWriter> segments;        // role sifter
  std::optional<DescriptorWriter> descriptors;  // role searcher
  WaitingReader results;
  std::mutex mu;  // the listener (a Cyclone thread) and live_workers() (the offload thread)
  std::array<Peer, kMaxPeers> peers{};
  std::size_t n_peers = 0;

  // Cyclone calls this once per change, naming the writer in last_publication_handle.
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t st, void* arg) {
    auto& self = *static_cast<Impl*>(arg);
    std::lock_guard lock(self.mu);
    auto* end = self.peers.begin() + self.n_peers;
    auto* p =
        std::find_if(self.peers.begin(), end, [&](const Peer& q) { return q.handle == st.last_publication_handle; });
    if (st.alive_count_change > 0) {
      if (p == end) {
        if (self.n_peers == kMaxPeers) return;  // more workers than any link needs: the extra ones stay unused
        *p = Peer{st.last_publication_handle, 0, true};
        ++self.n_peers;
      } else {
        p->alive = true;
      }
    } else if (p != end && (st.alive_count_change < 0 || st.not_alive_count_change > 0)) {
      // Alive -> not alive (lease expired) keeps the entry (it may come back); alive -> gone (deleted, unmatched)
      // as well: a later alive change reuses it.
      p->alive = false;
    }
  }
};

Result<WorkerLink> WorkerLink::open(std::shared_ptr<Participant> participant, WorkerRole role) {
  auto impl = std::make_unique<Impl>();
  impl->participant = participant;
  impl->role = role;
  std::string_view results_topic = kWorkerResultsTopic;
  if (role == WorkerRole::sifter) {
    auto w = SegmentWriter::open(participant, std::string(kSegmentsTopic));
    if (!w) return std::unexpected(w.error());
    impl->segments.emplace(std::move(*w));
  } else {
    auto w = DescriptorWriter::open(participant, std::string(kDescriptorsTopic));
    if (!w) return std::unexpected(w.error());
    impl->descriptors.emplace(std::move(*w));
    results_topic = kSearchResultsTopic;
  }
  const dds_entity_t t = dds_create_topic(participant->handle(), &rangesift_msgs_msg_dds__Detection__desc,
                                          results_topic.data(), nullptr, nullptr);
  if (t < 0) return fail(Errc::io, std::string("dds: topic \"") + results_topic.data() + "\": " + dds_strretcode(t));
  const Qos qos = results_qos(kDetectionHistory);
  if (auto st = impl->results.open(participant->handle(), t, qos.get(), std::string(results_topic)); !st)
    return std::unexpected(st.error());
  // Set right after the reader exists, before discovery can have matched a worker (that takes a round trip).
  dds_listener_t* l = dds_create_listener(impl.get());
  dds_lset_liveliness_changed(l, &Impl::on_liveliness);
  const dds_return_t rc = dds_set_listener(impl->results.reader(), l);
  dds_delete_listener(l);
  if (rc < 0) return fail(Errc::internal, std::string("dds: liveliness listener: ") + dds_strretcode(rc));
  return WorkerLink(std::move(impl));
}

WorkerLink::WorkerLink(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
WorkerLink::WorkerLink(WorkerLink&&) noexcept = default;
WorkerLink& WorkerLink::operator=(WorkerLink&&) noexcept = default;
WorkerLink::~WorkerLink() {
  // The listener must not run on a freed Impl: the reader goes first.
  if (impl_) (void)dds_set_listener(impl_->results.reader(), nullptr);
}

void WorkerLink::live_workers(std::vector<std::uint64_t>& out) {
  out.clear();
  std::array<dds_instance_handle_t, kMaxPeers> unresolved{};
  std::size_t n_unresolved = 0;
  {
    std::lock_guard lock(impl_->mu);
    for (std::size_t i = 0; i < impl_->n_peers; ++i) {
      const Peer& p = impl_->peers[i];
      if (!p.alive) continue;
      if (p.id == 0) {
        unresolved[n_unresolved++] = p.handle;
      } else {
        out.push_back(p.id);
      }
    }
  }
  // Cyclone is asked outside `mu`: its listener thread takes `mu` while it may hold Cyclone's own locks.
  for (std::size_t k = 0; k < n_unresolved; ++k) {
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(impl_->results.reader(), unresolved[k]);
    if (ep == nullptr) continue;  // not matched (any more): not a worker we can address
    const std::uint64_t id = fold_guid(ep->key);
    dds_builtintopic_free_endpoint(ep);
    std::lock_guard lock(impl_->mu);
    for (std::size_t i = 0; i < impl_->n_peers; ++i) {
      Peer& p = impl_->peers[i];
      if (p.handle != unresolved[k]) continue;
      p.id = id;
      if (p.alive) out.push_back(id);
      break;
    }
  }
}

Status WorkerLink::send(const SegmentSample& s) {
  if (!impl_->segments) return fail(Errc::invalid_argument, "dds: a searcher link sends descriptors, not segments");
  return impl_->segments->publish(s);
}

Status WorkerLink::send(const DescriptorSample& s) {
  if (!impl_->descriptors) return fail(Errc::invalid_argument, "dds: a sifter link sends segments, not descriptors");
  return impl_->descriptors->publish(s);
}

WorkerRole WorkerLink::role() const noexcept { return impl_->role; }

Status WorkerLink::take(std::vector<Detection>& out, Nanos timeout_ns) {
  return impl_->results.take<16>(timeout_ns, [&](const void* sample) {
    Detection& d = out.emplace_back();
    datagram_from_detection(sample, d.result);
    const char* name = static_cast<const rangesift_msgs_msg_dds__Detection_*>(sample)->object_name;
    if (name != nullptr) d.object_name = name;
  });
}

}  // namespace rangesift::dds
