// `rangesift worker --config FILE`: a remote SIFT + search worker over DDS. Takes segments from
// "rt/rangesift/segments" (best-effort, freshest wins), runs our SIFT and the database search with the
// configuration's [sift]/[search] settings, and answers with a Detection on "rt/rangesift/worker_results" whose
// writer asserts liveliness (lease dds::kWorkerLeaseNs), so the daemon side sees a dead worker (docs/dds.md).
// Segments addressed to another worker (the topic's key) are skipped; 0 = any worker.
#include <signal.h>

#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "dds/detections.hpp"
#include "dds/segments.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {
namespace {

// SIGTERM/SIGINT are blocked before any DDS thread exists and polled between segments: the worker deletes its
// writers on the way out, so readers see it leave at once instead of after the lease.
bool stop_requested(const sigset_t& set) {
  timespec zero{0, 0};
  return sigtimedwait(&set, nullptr, &zero) > 0;
}

}  // namespace

void register_worker(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("worker", "remote SIFT + search over DDS: segments in, detections out (docs/dds.md)");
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

    sigset_t stop_set;
    sigemptyset(&stop_set);
    sigaddset(&stop_set, SIGTERM);
    sigaddset(&stop_set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &stop_set, nullptr);

    auto participant = dds::Participant::open(cfg->dds);
    if (!participant) {
      std::fprintf(stderr, "rangesift worker: %s\n", participant.error().message().c_str());
      exit_code = 1;
      return;
    }
    auto segments = dds::SegmentReader::open(*participant, std::string(dds::kSegmentsTopic));
    auto results = dds::DetectionWriter::open(*participant, std::string(dds::kWorkerResultsTopic), dds::kWorkerLeaseNs);
    if (!segments || !results) {
      std::fprintf(stderr, "rangesift worker: %s\n",
                   (!segments ? segments.error() : results.error()).message().c_str());
      exit_code = 1;
      return;
    }
    // The daemon addresses each segment to one worker by this id (its results writer's GUID, which it discovers).
    const std::uint64_t self = results->endpoint_id();
    std::fprintf(stderr, "rangesift worker: id %016llx, domain %d, segments from \"%s\", results to \"%s\"\n",
                 static_cast<unsigned long long>(self), cfg->dds.domain_id, dds::kSegmentsTopic.data(),
                 dds::kWorkerResultsTopic.data());
    const Nanos end = a->seconds > 0 ? monotonic_ns() + static_cast<Nanos>(a->seconds * 1e9) : 0;
    std::vector<dds::SegmentSample> batch;
    sift::Features features;
    std::uint64_t sequence = 0;
    exit_code = 0;
    while (!stop_requested(stop_set) && (end == 0 || monotonic_ns() < end)) {
      if (auto st = segments->take(batch, 100'000'000); !st) {
        std::fprintf(stderr, "rangesift worker: %s\n", st.error().message().c_str());
        exit_code = 1;
        return;
      }
      for (auto& seg : batch) {
        if (seg.worker != 0 && seg.worker != self) continue;  // another worker's
        const cv::Mat img(static_cast<int>(seg.height), static_cast<int>(seg.width), CV_8UC1, seg.pixels.data());
        net::ResultDatagram d;
        d.sequence = sequence++;
        d.sid = seg.sid;
        d.frame_id = seg.frame_id;
        d.box_x = seg.box_x;
        d.box_y = seg.box_y;
        d.box_w = seg.box_w;
        d.box_h = seg.box_h;
        d.range_mm = seg.range_mm;
        d.scale = seg.scale;
        d.t_capture_ns = seg.t_capture_ns;
        d.flags = seg.flags;
        if (!sifter.process(img, features)) features.clear();  // too small or odd: an empty result, still answered
        d.descriptors = static_cast<std::uint32_t>(features.size());
        if (auto rec = searcher.process(features)) {
          d.object_id = rec->object_id;
          d.runner_up_id = rec->runner_up_id;
          d.votes = rec->votes;
          d.runner_up_votes = rec->runner_up_votes;
          if (rec->object_id >= 0) d.flags |= net::kRecognised;
        }
        d.t_publish_ns = monotonic_ns();
        const std::string_view name = d.object_id >= 0 ? database->object_name(d.object_id) : std::string_view();
        if (auto st = results->publish(d, name); !st) {
          std::fprintf(stderr, "rangesift worker: segment %llu: %s\n", static_cast<unsigned long long>(seg.sid),
                       st.error().message().c_str());
        }
      }
    }
  });
}

}  // namespace rangesift::tools
