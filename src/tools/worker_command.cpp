// `rangesift worker --config FILE`: a remote worker over DDS, in the role its file's [offload] mode names.
// SIFT + search (any mode but "remote-search"): takes segments from "rt/rangesift/segments" (best-effort, freshest
// wins), runs our SIFT and the database search with the configuration's [sift]/[search] settings, and answers with a
// Detection on "rt/rangesift/worker_results". Searcher ("remote-search"): takes descriptors from
// "rt/rangesift/descriptors", searches the database, answers on "rt/rangesift/search_results". The results writer's
// liveliness (lease dds::kWorkerLeaseNs) is manual: its answers and the processing loop assert it, so the daemon side
// sees a dead, frozen or hung worker, even one whose process and DDS threads still run (docs/dds.md). Samples
// addressed to another worker (the topic's key) are skipped; 0 = any worker.
#include <signal.h>

#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/reload.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "dds/descriptors.hpp"
#include "dds/detections.hpp"
#include "dds/segment_fields.hpp"
#include "dds/segments.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {
namespace {

// SIGTERM/SIGINT are blocked before any DDS thread exists and polled between segments: the worker deletes its
// writers on the way out, so readers see it leave at once instead of after the lease.
bool signalled(const sigset_t& set) {
  timespec zero{0, 0};
  return sigtimedwait(&set, nullptr, &zero) > 0;
}

// A result for the segment it answers (a segment or its descriptors): the segment's own fields.
template <class In>
net::ResultDatagram answer_for(const In& in, std::uint64_t sequence) {
  net::ResultDatagram d;
  d.sequence = sequence;
  dds::copy_segment_fields(in, d);
  return d;
}

void search_into(search::Searcher& searcher, const sift::Features& features, net::ResultDatagram& d) {
  d.descriptors = static_cast<std::uint32_t>(features.size());
  if (auto rec = searcher.process(features)) {
    d.object_id = rec->object_id;
    d.runner_up_id = rec->runner_up_id;
    d.votes = rec->votes;
    d.runner_up_votes = rec->runner_up_votes;
    if (rec->object_id >= 0) d.flags |= net::kRecognised;
  }
}

// A descriptor sample as the Searcher's query (buffers reused); only x, y of a keypoint travel, which is all the
// search reads. The reader has checked the sizes against `count`.
void features_from(const dds::DescriptorSample& in, sift::Features& f) {
  f.clear();
  f.descriptors.assign(in.descriptors.begin(), in.descriptors.end());
  f.keypoints.resize(in.count);
  for (std::size_t k = 0; k < in.count; ++k) {
    f.keypoints[k] = sift::Keypoint{};
    f.keypoints[k].x = in.xy[2 * k];
    f.keypoints[k].y = in.xy[2 * k + 1];
  }
}

}  // namespace

void register_worker(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("worker",
                                 "remote SIFT + search over DDS: segments in, detections out; with [offload] mode = "
                                 "\"remote-search\" a searcher: descriptors in (docs/dds.md)");
  struct Args {
    std::string config = "/etc/rangesift/rangesift.toml";
    double seconds = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "configuration: [dds] domain/interfaces, [sift], [search] database")
      ->capture_default_str();
  cmd->add_option("--seconds", a->seconds, "exit after this many seconds (0 = until SIGTERM/SIGINT)");
  cmd->callback([a, &exit_code] {
    auto cfg = config::load_file(a->config, environ);
    if (!cfg) {
      std::fprintf(stderr, "rangesift worker: %s\n", cfg.error().message().c_str());
      exit_code = 2;
      return;
    }
    auto database = db::Database::open(cfg->search.database);
    if (!database) {
      std::fprintf(stderr, "rangesift worker: search.database: %s\n", database.error().message().c_str());
      exit_code = 1;
      return;
    }
    const config::RuntimeParams params = config::runtime_params(*cfg);
    const sift::SiftOptions sift_options = daemon::make_sift_options(*cfg, params);
    const search::SearchOptions search_options = daemon::make_search_options(*cfg, params);
    if (auto st = sift::validate(sift_options); !st) {
      std::fprintf(stderr, "rangesift worker: sift: %s\n", st.error().message().c_str());
      exit_code = 2;
      return;
    }
    if (auto st = search::validate(search_options); !st) {
      std::fprintf(stderr, "rangesift worker: search: %s\n", st.error().message().c_str());
      exit_code = 2;
      return;
    }
    sift::Sifter sifter(sift_options);
    search::Searcher searcher(*database, search_options);

    sigset_t stop_set, hup_set;
    sigemptyset(&stop_set);
    sigaddset(&stop_set, SIGTERM);
    sigaddset(&stop_set, SIGINT);
    sigemptyset(&hup_set);
    sigaddset(&hup_set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &stop_set, nullptr);
    pthread_sigmask(SIG_BLOCK, &hup_set, nullptr);
    // SIGHUP, as the daemon takes it: the file again; its runtime parameters (of which a worker uses [sift] octaves
    // and [search] cutoff and min_votes) apply from the next sample; a rejected file changes nothing; any other
    // changed key needs a restart and is named. So one SIGHUP to the daemon and its workers keeps them in step.
    daemon::FlatToml running;
    if (auto flat = daemon::flatten_toml_file(a->config); flat) running = std::move(*flat);
    std::uint64_t reloads = 0;
    auto reload = [&] {
      daemon::ReloadReport report;
      report.number = ++reloads;
      auto fresh = daemon::read_for_reload(a->config, environ);
      if (!fresh) {
        report.rejected = fresh.error().message();
        std::fprintf(stderr, "rangesift worker: SIGHUP: %s\n", report.line().c_str());
        return;
      }
      const daemon::ReloadPlan plan = daemon::plan_reload(running, fresh->flat, fresh->config);
      report.restart = plan.restart;
      for (const auto& c : plan.cameras) report.restart.push_back(c.key);  // a worker has no cameras
      const config::RuntimeParams p = config::runtime_params(fresh->config);
      if (!plan.runtime.empty()) {
        // Both checked before either changes, so SIFT and search never run on a mix of old and new.
        const sift::SiftOptions so = daemon::make_sift_options(*cfg, p);
        const search::SearchOptions qo = daemon::make_search_options(*cfg, p);
        Status st = sift::validate(so);
        if (st) st = search::validate(qo);
        if (st) st = sifter.set_options(so);
        if (st) st = searcher.set_options(qo);
        if (st) {
          report.applied = plan.runtime;
        } else {
          for (const auto& k : plan.runtime) report.failed.push_back(k + ": " + st.error().message());
        }
      }
      running = daemon::in_force_after(running, fresh->flat, report);
      std::fprintf(stderr, "rangesift worker: SIGHUP: %s\n", report.line().c_str());
    };

    auto participant = dds::Participant::open(cfg->dds);
    if (!participant) {
      std::fprintf(stderr, "rangesift worker: %s\n", participant.error().message().c_str());
      exit_code = 1;
      return;
    }
    // The role is the file's: a searcher has a topic pair of its own, so no daemon takes it for a SIFT worker.
    const bool searcher_role = cfg->offload.mode == config::OffloadMode::remote_search;
    const std::string in_topic(searcher_role ? dds::kDescriptorsTopic : dds::kSegmentsTopic);
    const std::string out_topic(searcher_role ? dds::kSearchResultsTopic : dds::kWorkerResultsTopic);
    std::optional<dds::SegmentReader> segments;
    std::optional<dds::DescriptorReader> descriptors;
    Status opened;
    if (searcher_role) {
      auto r = dds::DescriptorReader::open(*participant, in_topic);
      if (r)
        descriptors.emplace(std::move(*r));
      else
        opened = std::unexpected(r.error());
    } else {
      auto r = dds::SegmentReader::open(*participant, in_topic);
      if (r)
        segments.emplace(std::move(*r));
      else
        opened = std::unexpected(r.error());
    }
    auto results = dds::DetectionWriter::open(*participant, out_topic, dds::kWorkerLeaseNs, dds::Liveliness::manual);
    if (!opened || !results) {
      std::fprintf(stderr, "rangesift worker: %s\n", (!opened ? opened.error() : results.error()).message().c_str());
      exit_code = 1;
      return;
    }
    // The daemon addresses each segment to one worker by this id (its results writer's GUID, which it discovers).
    const std::uint64_t self = results->endpoint_id();
    std::fprintf(stderr, "rangesift worker: id %016llx (%s), domain %d, %s from \"%s\", results to \"%s\"\n",
                 static_cast<unsigned long long>(self), searcher_role ? "searcher" : "SIFT + search",
                 cfg->dds.domain_id, searcher_role ? "descriptors" : "segments", in_topic.c_str(), out_topic.c_str());
    const Nanos end = a->seconds > 0 ? monotonic_ns() + static_cast<Nanos>(a->seconds * 1e9) : 0;
    std::vector<dds::SegmentSample> batch;
    std::vector<dds::DescriptorSample> desc_batch;
    sift::Features features;
    std::uint64_t sequence = 0, bad_seen = 0;
    // Liveliness: every answer written asserts it; a turn of the loop (at most the take's 100 ms) asserts it
    // explicitly only when nothing was written for a quarter of the lease, so a busy worker sends no extra message.
    Nanos last_alive_ns = monotonic_ns();
    auto alive = [&] {
      if (monotonic_ns() - last_alive_ns < dds::kWorkerLeaseNs / 4) return;
      if (auto st = results->assert_alive(); !st)
        std::fprintf(stderr, "rangesift worker: %s\n", st.error().message().c_str());
      last_alive_ns = monotonic_ns();
    };
    auto publish = [&](net::ResultDatagram& d) {
      d.t_publish_ns = monotonic_ns();
      const std::string_view name = d.object_id >= 0 ? database->object_name(d.object_id) : std::string_view();
      if (auto st = results->publish(d, name); st) {
        last_alive_ns = d.t_publish_ns;
      } else {
        std::fprintf(stderr, "rangesift worker: segment %llu: %s\n", static_cast<unsigned long long>(d.sid),
                     st.error().message().c_str());
      }
    };
    exit_code = 0;
    while (!signalled(stop_set) && (end == 0 || monotonic_ns() < end)) {
      if (signalled(hup_set)) reload();
      alive();
      const Status st = searcher_role ? descriptors->take(desc_batch, 100'000'000) : segments->take(batch, 100'000'000);
      if (!st) {
        std::fprintf(stderr, "rangesift worker: %s\n", st.error().message().c_str());
        exit_code = 1;
        return;
      }
      if (searcher_role && descriptors->bad() != bad_seen) {
        bad_seen = descriptors->bad();
        std::fprintf(stderr, "rangesift worker: refused a descriptor sample (%llu so far): %s\n",
                     static_cast<unsigned long long>(bad_seen), descriptors->last_problem().c_str());
      }
      for (auto& in : desc_batch) {
        if (in.worker != 0 && in.worker != self) continue;  // another searcher's
        net::ResultDatagram d = answer_for(in, sequence++);
        features_from(in, features);
        search_into(searcher, features, d);
        publish(d);
      }
      for (auto& seg : batch) {
        if (seg.worker != 0 && seg.worker != self) continue;  // another worker's
        const cv::Mat img(static_cast<int>(seg.height), static_cast<int>(seg.width), CV_8UC1, seg.pixels.data());
        net::ResultDatagram d = answer_for(seg, sequence++);
        // Too small or odd: an empty result, still answered (the size check first: a refusal's message allocates).
        if (!sift::large_enough(img.cols, img.rows) || !sifter.process(img, features)) features.clear();
        search_into(searcher, features, d);
        publish(d);
      }
    }
  });
}

}  // namespace rangesift::tools
