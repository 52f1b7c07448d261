// `rangesift record`: attaches to a running daemon's taps and writes the fused pairs (or the raw camera frames)
// to a recording, with a duration and size limit and a progress line.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "record/codec.hpp"
#include "record/writer.hpp"
#include "tap/tap_subscriber.hpp"
#include "tools/commands.hpp"

namespace rangesift::tools {
namespace {

std::atomic<bool> g_interrupted{false};  // set by SIGINT/SIGTERM: the only state a signal handler may touch
void on_signal(int) { g_interrupted.store(true); }

record::StreamInfo stream_from(const tap::ImageView& v, std::uint16_t id, std::string name, record::StreamRole role) {
  record::StreamInfo s;
  s.id = id;
  s.role = role;
  s.format = v.meta.format;
  s.width = v.meta.width;
  s.height = v.meta.height;
  s.range_unit_mm = v.meta.range_unit_mm;
  s.range_invalid_high = v.meta.range_invalid_high;
  s.name = std::move(name);
  return s;
}

record::FrameRecord record_from(const tap::ImageView& v, std::uint16_t stream) {
  record::FrameRecord r;
  r.stream_id = stream;
  r.format = v.meta.format;
  r.status = v.meta.status;
  r.width = v.meta.width;
  r.height = v.meta.height;
  r.frame_id = v.meta.frame_id;
  r.t_capture_ns = v.meta.t_capture_ns;
  r.t_dequeue_ns = v.meta.t_dequeue_ns;
  r.range_unit_mm = v.meta.range_unit_mm;
  r.range_invalid_high = v.meta.range_invalid_high;
  return r;
}

struct Args {
  std::string config, out, streams = "fused", instance = "rangesiftd";
  double duration_s = 0, max_size_mb = 0;
  bool zstd = false;
};

int run_record(const Args& a) {
  if (a.streams != "fused" && a.streams != "raw") {
    std::fprintf(stderr, "rangesift record: --streams must be 'fused' or 'raw', not '%s'\n", a.streams.c_str());
    return 2;
  }
  std::string config_text;
  if (!a.config.empty()) {
    std::ifstream in(a.config);
    if (!in) {
      std::fprintf(stderr, "rangesift record: cannot read --config %s\n", a.config.c_str());
      return 2;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    config_text = ss.str();
  }
  const bool fused = a.streams == "fused";
  tap::SubscribeOptions so;
  so.instance = a.instance;
  so.queue_depth = 4;  // a little slack for the disk
  so.kinds = {fused ? tap::WireKind::fused : tap::WireKind::raw};
  auto sub = tap::TapSubscriber::create(so);
  if (!sub) {
    std::fprintf(stderr, "rangesift record: %s\n", sub.error().message().c_str());
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  record::WriterOptions wo;
  if (a.zstd) wo.codec = record::Codec::zstd;
  std::unique_ptr<record::Writer> writer;
  std::map<std::uint16_t, tap::ImageView> raw_streams_seen;  // metadata of each stream's first frame
  std::uint64_t frames = 0, gaps = 0, last_seq = 0;
  bool have_seq = false;
  const Nanos t0 = monotonic_ns();
  Nanos next_progress = t0;
  const auto limit_bytes = static_cast<std::uint64_t>(a.max_size_mb * 1e6);
  int status = 0;
  std::fprintf(stderr, "rangesift record: waiting for %s frames from '%s'...\n", a.streams.c_str(), a.instance.c_str());
  while (!g_interrupted.load()) {
    const Nanos now = monotonic_ns();
    if (a.duration_s > 0 && writer && now - t0 >= static_cast<Nanos>(a.duration_s * 1e9)) break;
    if (limit_bytes > 0 && writer && writer->bytes() >= limit_bytes) break;
    if (now >= next_progress && writer) {
      next_progress = now + 500'000'000;
      std::fprintf(stderr, "\rrecording %s: %llu frames, %.1f MB, %.1f s, %llu missed   ", a.out.c_str(),
                   static_cast<unsigned long long>(frames), static_cast<double>(writer->bytes()) / 1e6,
                   ns_to_ms(now - t0) / 1000, static_cast<unsigned long long>(gaps));
    }
    (*sub)->wait(100'000'000);
    while (auto s = (*sub)->take(so.kinds[0])) {
      const auto* h = reinterpret_cast<const tap::WireHeader*>(s->bytes().data());
      if (s->bytes().size() >= sizeof(tap::WireHeader)) {
        if (have_seq && h->sequence > last_seq + 1) gaps += h->sequence - last_seq - 1;
        last_seq = h->sequence;
        have_seq = true;
      }
      if (fused) {
        auto f = tap::decode_fused(s->bytes());
        if (!f) {
          std::fprintf(stderr, "\nrangesift record: %s\n", f.error().message().c_str());
          continue;
        }
        if (!writer) {
          record::RecordingHeader hdr;
          hdr.streams = {stream_from(f->colour, 0, "colour", record::StreamRole::colour),
                         stream_from(f->range, 1, "range", record::StreamRole::range)};
          hdr.config_text = config_text;
          hdr.source = "rangesift record (fused) from instance " + a.instance;
          hdr.created_unix_ns =
              std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                  .count();
          auto w = record::Writer::create(a.out, hdr, wo);
          if (!w) {
            std::fprintf(stderr, "rangesift record: %s\n", w.error().message().c_str());
            return 1;
          }
          writer = std::move(*w);
        }
        auto st = writer->append(record_from(f->colour, 0), f->colour.pixels);
        if (st) st = writer->append(record_from(f->range, 1), f->range.pixels);
        if (!st) {
          std::fprintf(stderr, "\nrangesift record: %s\n", st.error().message().c_str());
          status = 1;
          g_interrupted.store(true);
          break;
        }
        frames += 2;
      } else {
        auto r = tap::decode_raw(s->bytes());
        if (!r) continue;
        if (!writer) {
          // The raw streams are the ones seen in the first second.
          raw_streams_seen.emplace(r->wire->stream_id, tap::ImageView{r->image.meta, {}});
          if (monotonic_ns() - t0 < 1'000'000'000) continue;
          record::RecordingHeader hdr;
          for (const auto& [id, first] : raw_streams_seen) {
            const bool range =
                first.meta.format == PixelFormat::range_u16 || first.meta.format == PixelFormat::range_f32;
            hdr.streams.push_back(stream_from(first, id, "camera" + std::to_string(id),
                                              range ? record::StreamRole::range : record::StreamRole::colour));
          }
          hdr.config_text = config_text;
          hdr.source = "rangesift record (raw) from instance " + a.instance;
          auto w = record::Writer::create(a.out, hdr, wo);
          if (!w) {
            std::fprintf(stderr, "rangesift record: %s\n", w.error().message().c_str());
            return 1;
          }
          writer = std::move(*w);
          continue;
        }
        // A stream that appeared after the first second is not in the header: its frames are refused.
        if (writer->append(record_from(r->image, r->wire->stream_id), r->image.pixels)) ++frames;
      }
    }
  }
  if (!writer) {
    std::fprintf(stderr, "rangesift record: no frames received; nothing written\n");
    return 1;
  }
  if (auto st = writer->close(); !st) {
    std::fprintf(stderr, "\nrangesift record: %s\n", st.error().message().c_str());
    return 1;
  }
  if (status != 0) {
    // Frames still in the writer's buffer when the write failed are not in the file: do not count them as recorded.
    std::fprintf(stderr,
                 "rangesift record: stopped; %s holds the complete records written before the error (check it with "
                 "`rangesift play --info %s`)\n",
                 a.out.c_str(), a.out.c_str());
    return status;
  }
  std::fprintf(stderr, "\rrecorded %s: %llu frames, %.1f MB, %.1f s, %llu missed          \n", a.out.c_str(),
               static_cast<unsigned long long>(frames), static_cast<double>(writer->bytes()) / 1e6,
               ns_to_ms(monotonic_ns() - t0) / 1000, static_cast<unsigned long long>(gaps));
  return status;
}

}  // namespace

void register_record(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("record", "record a running daemon's fused (or raw) frames from its taps");
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "the daemon's configuration (stored in the recording's header)");
  cmd->add_option("--duration", a->duration_s, "stop after this many seconds (0 = until Ctrl-C)");
  cmd->add_option("--max-size", a->max_size_mb, "stop at this many MB (0 = no limit)");
  cmd->add_option("--streams", a->streams, "fused (colour/range pairs) or raw (each camera)")->capture_default_str();
  cmd->add_option("--instance", a->instance, "the daemon's tap instance (RANGESIFT_TAP_INSTANCE)")
      ->capture_default_str();
  cmd->add_flag("--zstd", a->zstd, "compress records with zstd (level 1)");
  cmd->add_option("--out", a->out, "the recording to write")->required();
  cmd->callback([a, &exit_code] { exit_code = run_record(*a); });
}

}  // namespace rangesift::tools
