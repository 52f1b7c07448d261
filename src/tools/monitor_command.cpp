// `rangesift monitor`: subscribes to a daemon's taps; a terminal view of per-stage fps/latency/drops refreshing in
// place, and annotated snapshots (colour frame, segment boxes, SIDs, ranges, recognised objects) as PNG.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tap/tap_subscriber.hpp"
#include "tools/commands.hpp"

namespace rangesift::tools {
namespace {

std::atomic<bool> g_stop{false};  // SIGINT/SIGTERM
void on_stop(int) { g_stop.store(true); }

struct SegmentMark {
  std::uint32_t sid = 0;
  cv::Rect box;
  float distance_m = 0;
  std::string object;
  std::uint32_t votes = 0;
};

// A distinct, readable colour per SID.
cv::Scalar colour_for(std::uint32_t sid) {
  static const cv::Scalar palette[] = {{60, 180, 75},  {48, 130, 245}, {0, 225, 255},  {200, 130, 0}, {180, 30, 145},
                                       {240, 240, 70}, {230, 50, 240}, {60, 245, 210}, {75, 25, 230}, {128, 128, 0}};
  return palette[sid % (sizeof palette / sizeof palette[0])];
}

void label(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& bg) {
  const double scale = std::max(0.4, img.cols / 1400.0);
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  at.y = std::max(at.y, sz.height + 4);
  at.x = std::clamp(at.x, 0, std::max(0, img.cols - sz.width - 4));
  cv::rectangle(img, {at.x, at.y - sz.height - 4}, {at.x + sz.width + 4, at.y + base}, bg, cv::FILLED);
  cv::putText(img, text, {at.x + 2, at.y - 2}, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 1, cv::LINE_AA);
}

cv::Mat annotate(const tap::ImageView& colour, const std::vector<SegmentMark>& marks, std::uint64_t fused_id) {
  cv::Mat img;
  auto* p = const_cast<std::byte*>(colour.pixels.data());
  if (colour.meta.format == PixelFormat::grey8) {
    cv::cvtColor(cv::Mat(colour.meta.height, colour.meta.width, CV_8U, p), img, cv::COLOR_GRAY2BGR);
  } else if (colour.meta.format == PixelFormat::rgb8) {
    cv::cvtColor(cv::Mat(colour.meta.height, colour.meta.width, CV_8UC3, p), img, cv::COLOR_RGB2BGR);
  } else {
    img = cv::Mat(colour.meta.height, colour.meta.width, CV_8UC3, p).clone();
  }
  // Small frames are scaled up so labels stay legible.
  const double k = img.cols < 640 ? 640.0 / img.cols : 1.0;
  if (k != 1.0) cv::resize(img, img, {}, k, k, cv::INTER_NEAREST);
  const int thick = std::max(2, img.cols / 400);
  for (const auto& m : marks) {
    const cv::Rect r(static_cast<int>(m.box.x * k), static_cast<int>(m.box.y * k), static_cast<int>(m.box.width * k),
                     static_cast<int>(m.box.height * k));
    const auto c = m.object.empty() ? cv::Scalar(200, 200, 200) : colour_for(m.sid);
    cv::rectangle(img, r, c, m.object.empty() ? 1 : thick, cv::LINE_AA);
    char text[128];
    if (m.object.empty()) {
      std::snprintf(text, sizeof text, "SID %u  %.2f m", m.sid, static_cast<double>(m.distance_m));
    } else {
      std::snprintf(text, sizeof text, "SID %u  %s (%u)  %.2f m", m.sid, m.object.c_str(), m.votes,
                    static_cast<double>(m.distance_m));
    }
    label(img, text, {r.x, r.y - 2}, c);
  }
  char head[96];
  std::snprintf(head, sizeof head, "frame %llu   %zu segments", static_cast<unsigned long long>(fused_id),
                marks.size());
  label(img, head, {4, 4}, {255, 255, 255});
  return img;
}

void print_stages(const tap::WireResult* r, std::uint64_t fused_seen, std::uint64_t missed) {
  std::printf("\033[H\033[J");  // home + clear: the table refreshes in place
  std::printf("rangesift monitor   frames seen %llu, missed by this monitor %llu\n\n",
              static_cast<unsigned long long>(fused_seen), static_cast<unsigned long long>(missed));
  std::printf("%-16s %8s %10s %10s %10s %12s %8s\n", "stage", "fps", "p50 ms", "p99 ms", "max ms", "cycles", "drops");
  if (r == nullptr) {
    std::printf("(no results yet)\n");
  } else {
    for (std::uint32_t i = 0; i < r->stage_count; ++i) {
      const auto& s = r->stages[i];
      std::printf("%-16.23s %8.1f %10.2f %10.2f %10.2f %12llu %8llu\n", s.name, static_cast<double>(s.fps),
                  static_cast<double>(s.p50_ms), static_cast<double>(s.p99_ms), static_cast<double>(s.max_ms),
                  static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.drops));
    }
    std::printf("\nlatest result: frame %llu, capture -> result %.1f ms\n",
                static_cast<unsigned long long>(r->fused_id), ns_to_ms(r->t_result_ns - r->t_capture_ns));
  }
  std::fflush(stdout);
}

struct Args {
  std::string config, snapshot, instance = "rangesiftd";
  double every_s = 0;
};

int run_monitor(const Args& a) {
  tap::SubscribeOptions so;
  so.instance = a.instance;
  so.queue_depth = 2;
  so.kinds = {tap::WireKind::fused, tap::WireKind::segment, tap::WireKind::result};
  auto sub = tap::TapSubscriber::create(so);
  if (!sub) {
    std::fprintf(stderr, "rangesift monitor: %s\n", sub.error().message().c_str());
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const bool once = !a.snapshot.empty() && a.every_s <= 0;
  const bool terminal = !once;
  // The newest fused frame is kept (its chunk held) until a newer one arrives; segments/results by frame.
  std::map<std::uint64_t, tap::Sample> frames;
  std::map<std::uint64_t, std::map<std::uint32_t, SegmentMark>> marks;
  tap::Sample last_result;
  std::uint64_t seen = 0, missed = 0, last_seq = 0;
  Nanos next_snapshot = monotonic_ns() + (once ? 2'000'000'000 : static_cast<Nanos>(a.every_s * 1e9));
  Nanos next_print = 0;
  const Nanos give_up = monotonic_ns() + 10'000'000'000;
  while (!g_stop.load()) {
    (*sub)->wait(100'000'000);
    while (auto s = (*sub)->take(tap::WireKind::fused)) {
      auto f = tap::decode_fused(s->bytes());
      if (!f) continue;
      if (seen > 0 && f->wire->header.sequence > last_seq + 1) missed += f->wire->header.sequence - last_seq - 1;
      last_seq = f->wire->header.sequence;
      ++seen;
      frames[f->wire->fused_id] = std::move(*s);
      // Keep two frames: the newest one's segments may still be on their way.
      while (frames.size() > 2) frames.erase(frames.begin());
    }
    while (auto s = (*sub)->take(tap::WireKind::segment)) {
      auto v = tap::decode_segment(s->bytes());
      if (!v) continue;
      auto& m = marks[v->wire->fused_id][v->wire->sid];
      m.sid = v->wire->sid;
      m.box = {v->wire->box[0], v->wire->box[1], v->wire->box[2], v->wire->box[3]};
      m.distance_m = v->wire->distance_m;
    }
    while (auto s = (*sub)->take(tap::WireKind::result)) {
      auto r = tap::decode_result(s->bytes());
      if (!r) continue;
      for (std::uint32_t i = 0; i < (*r)->entry_count; ++i) {
        const auto& e = (*r)->entries[i];
        auto& m = marks[(*r)->fused_id][e.sid];
        m.sid = e.sid;
        m.box = {e.box[0], e.box[1], e.box[2], e.box[3]};
        m.distance_m = e.distance_m;
        m.object.assign(e.object, strnlen(e.object, sizeof e.object));
        m.votes = e.votes;
      }
      last_result = std::move(*s);
    }
    while (marks.size() > 8) marks.erase(marks.begin());
    const Nanos now = monotonic_ns();
    if (terminal && now >= next_print) {
      next_print = now + 500'000'000;
      const tap::WireResult* r = nullptr;
      if (last_result) {
        if (auto d = tap::decode_result(last_result.bytes())) r = *d;
      }
      print_stages(r, seen, missed);
    }
    if (!a.snapshot.empty() && now >= next_snapshot && !frames.empty()) {
      // The older of the two kept frames: its segments and results are complete by now.
      const auto& [id, sample] = *frames.begin();
      auto f = tap::decode_fused(sample.bytes());
      std::vector<SegmentMark> list;
      if (auto it = marks.find(id); it != marks.end()) {
        for (const auto& [sid, m] : it->second) list.push_back(m);
      }
      if (f) {
        const cv::Mat img = annotate(f->colour, list, id);
        if (!cv::imwrite(a.snapshot, img)) {
          std::fprintf(stderr, "rangesift monitor: cannot write %s\n", a.snapshot.c_str());
          return 1;
        }
        if (once) {
          std::printf("snapshot of frame %llu (%zu segments) written to %s\n", static_cast<unsigned long long>(id),
                      list.size(), a.snapshot.c_str());
          return 0;
        }
      }
      next_snapshot = now + static_cast<Nanos>(a.every_s * 1e9);
    }
    if (once && seen == 0 && now > give_up) {
      std::fprintf(stderr, "rangesift monitor: no frames from '%s' within 10 s (is the daemon running with taps?)\n",
                   a.instance.c_str());
      return 1;
    }
  }
  std::printf("\n");
  return 0;
}

}  // namespace

void register_monitor(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("monitor", "watch a running daemon through its taps (stage table, annotated PNG)");
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "the daemon's configuration (for reference; names come from the taps)");
  cmd->add_option("--snapshot", a->snapshot, "write an annotated PNG of the colour frame (once, or --every S)");
  cmd->add_option("--every", a->every_s, "rewrite the snapshot every S seconds");
  cmd->add_option("--instance", a->instance, "the daemon's tap instance (RANGESIFT_TAP_INSTANCE)")
      ->capture_default_str();
  cmd->callback([a, &exit_code] { exit_code = run_monitor(*a); });
}

}  // namespace rangesift::tools
