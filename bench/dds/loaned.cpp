#include "loaned.hpp"

#include <dds/dds.h>
#include <dds/ddsc/dds_loan_api.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "Blob.h"
#include "dds/participant.hpp"
#include "pinger.hpp"

namespace rangesift::bench {

config::DdsSection shared_memory_on_lo(int domain_id) {
  config::DdsSection s;
  s.interfaces = {"lo"};
  s.domain_id = domain_id;
  s.xml = dds::cyclone_xml(s);
  s.xml.insert(s.xml.rfind("</Domain>"), "<SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel></SharedMemory>");
  return s;
}

}  // namespace rangesift::bench

namespace rangesift::bench::loaned {
namespace {

constexpr const char* kPingTopic = "rt/rangesift_bench/blob_ping";
constexpr const char* kPongTopic = "rt/rangesift_bench/blob_pong";
constexpr std::uint32_t kTakeBatch = 16;

// A writer and a reader of Blob on one participant, with the QoS Cyclone needs for shared memory (keep-last,
// volatile: the defaults) and the segments' best effort.
class BlobEndpoints {
 public:
  static std::unique_ptr<BlobEndpoints> open(const config::DdsSection& s, const char* out_topic, const char* in_topic) {
    auto participant = dds::Participant::open(s);
    if (!participant) {
      std::fprintf(stderr, "bench_dds shm-loan: %s\n", participant.error().message().c_str());
      return nullptr;
    }
    auto e = std::unique_ptr<BlobEndpoints>(new BlobEndpoints(*participant));  // NOLINT: private constructor
    const dds_entity_t pp = e->participant_->handle();
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 4);
    const dds_entity_t out = dds_create_topic(pp, &rangesift_bench_Blob_desc, out_topic, qos, nullptr);
    const dds_entity_t in = dds_create_topic(pp, &rangesift_bench_Blob_desc, in_topic, qos, nullptr);
    e->writer_ = out < 0 ? out : dds_create_writer(pp, out, qos, nullptr);
    e->reader_ = in < 0 ? in : dds_create_reader(pp, in, qos, nullptr);
    dds_delete_qos(qos);
    e->waitset_ = dds_create_waitset(pp);
    const dds_entity_t cond = e->reader_ < 0 ? e->reader_ : dds_create_readcondition(e->reader_, DDS_ANY_STATE);
    if (e->writer_ < 0 || e->reader_ < 0 || e->waitset_ < 0 || cond < 0 ||
        dds_waitset_attach(e->waitset_, cond, 0) < 0) {
      std::fprintf(stderr, "bench_dds shm-loan: topics, writer or reader: %s\n",
                   dds_strretcode(e->writer_ < 0   ? e->writer_
                                  : e->reader_ < 0 ? e->reader_
                                                   : cond));
      return nullptr;
    }
    if (!dds_is_loan_available(e->writer_)) {
      std::fprintf(stderr, "bench_dds shm-loan: the writer cannot loan (no RouDi, or shared memory not enabled)\n");
      return nullptr;
    }
    return e;
  }

  [[nodiscard]] bool matched() const {
    dds_publication_matched_status_t pub{};
    dds_subscription_matched_status_t sub{};
    return dds_get_publication_matched_status(writer_, &pub) == 0 &&
           dds_get_subscription_matched_status(reader_, &sub) == 0 && pub.current_count > 0 && sub.current_count > 0;
  }

  // A loaned sample filled by `fill(Blob&)`, then written (the write hands the loan back).
  template <class Fill>
  bool write(Fill&& fill) {
    void* p = nullptr;
    if (dds_loan_sample(writer_, &p) != DDS_RETCODE_OK || p == nullptr) return false;
    auto* blob = static_cast<rangesift_bench_Blob*>(p);
    fill(*blob);
    return dds_write(writer_, blob) == DDS_RETCODE_OK;
  }

  // Waits up to `timeout` for data, then takes every sample as a loan and hands each valid one to `on(const Blob&)`.
  template <class On>
  void take(Nanos timeout, On&& on) {
    if (dds_waitset_wait(waitset_, nullptr, 0, timeout) <= 0) return;
    for (;;) {
      void* samples[kTakeBatch] = {};
      dds_sample_info_t infos[kTakeBatch];
      const dds_return_t n = dds_take(reader_, samples, infos, kTakeBatch, kTakeBatch);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[i].valid_data) on(*static_cast<const rangesift_bench_Blob*>(samples[i]));
      (void)dds_return_loan(reader_, samples, n);
      if (n < static_cast<dds_return_t>(kTakeBatch)) return;
    }
  }

 private:
  explicit BlobEndpoints(std::shared_ptr<dds::Participant> p) : participant_(std::move(p)) {}
  std::shared_ptr<dds::Participant> participant_;  // deleting it deletes the entities below (and leaves RouDi)
  dds_entity_t writer_ = -1, reader_ = -1, waitset_ = -1;
};

// The loaned endpoints as a Pinger link.
class LoanLink {
 public:
  explicit LoanLink(BlobEndpoints& e) : e_(e), payload_(sizeof(rangesift_bench_Blob::data)) {
    for (std::size_t i = 0; i < payload_.size(); ++i) payload_[i] = static_cast<std::uint8_t>(i * 31);
  }
  bool matched() { return e_.matched(); }
  void send(std::uint64_t id, std::uint32_t flags) {
    if (!e_.write([&](rangesift_bench_Blob& b) {
          b.seq = id;
          b.count = 0;
          b.flags = flags;
          std::memcpy(b.data, payload_.data(), payload_.size());
        }))
      ++write_failures_;
  }
  void take(std::vector<Pong>& out, Nanos timeout) {
    out.clear();
    e_.take(timeout, [&](const rangesift_bench_Blob& b) { out.push_back({b.seq, b.count}); });
  }
  [[nodiscard]] std::size_t bytes() const { return payload_.size(); }
  [[nodiscard]] std::uint64_t write_failures() const { return write_failures_; }

 private:
  BlobEndpoints& e_;
  std::vector<std::uint8_t> payload_;
  std::uint64_t write_failures_ = 0;
};

}  // namespace

int echo(const config::DdsSection& s) {
  auto e = BlobEndpoints::open(s, kPongTopic, kPingTopic);
  if (!e) return 1;
  std::uint64_t counted = 0;
  for (const Nanos until = monotonic_ns() + kEchoLifetimeNs; monotonic_ns() < until && !stop_requested();) {
    e->take(100'000'000, [&](const rangesift_bench_Blob& ping) {
      if ((ping.flags & kCountOnly) != 0) {
        ++counted;
        return;
      }
      (void)e->write([&](rangesift_bench_Blob& pong) {
        pong.seq = ping.seq;
        pong.count = counted;
        pong.flags = 0;
        std::memcpy(pong.data, ping.data, sizeof pong.data);
      });
    });
  }
  return 0;
}

bool run_row(const config::DdsSection& s, const Forked& echo, const TransportOptions& options) {
  if (!echo.ok() || !echo.go()) {
    std::fprintf(stderr, "bench_dds: cannot start the shm-loan echo process\n");
    return false;
  }
  auto e = BlobEndpoints::open(s, kPingTopic, kPongTopic);
  if (!e) return false;
  LoanLink link(*e);
  Pinger pinger(link);
  if (!pinger.matched(10'000'000'000)) {
    std::fprintf(stderr, "bench_dds: the shm-loan echo did not match within 10 s\n");
    return false;
  }
  usleep(300'000);               // both directions matched on both sides
  (void)pinger.round_trips(20);  // warm-up
  const Latency l = pinger.round_trips(options.round_trips);
  const Burst b = pinger.burst(options.burst);
  bool ok = print_row("shm-loan", link.bytes(), l, b);
  if (l.datagrams >= 1) {
    std::fprintf(stderr,
                 "bench_dds: shm-loan: %.1f UDP datagrams per round trip: the samples did not go through RouDi\n",
                 l.datagrams);
    ok = false;
  }
  if (link.write_failures() > 0) {
    ok = false;
    std::printf("  shm-loan: %llu loans or writes failed (RouDi's 512 KiB pool exhausted?)\n",
                static_cast<unsigned long long>(link.write_failures()));
  }
  return ok;
}

}  // namespace rangesift::bench::loaned
