// `rangesift play FILE [--fast] [--loop] [--info]`: checks or replays a recording. --info prints the header and
// per-stream record counts and says where damage starts; exit status 1 on corruption, 3 if cut short/unclosed.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "base/log.hpp"
#include "record/codec.hpp"
#include "record/playback_camera.hpp"
#include "record/reader.hpp"
#include "tools/commands.hpp"

namespace rangesift::tools {
namespace {

int print_info(const std::string& path) {
  auto reader = record::Reader::open(path);
  if (!reader) {
    std::fprintf(stderr, "rangesift play: %s\n", reader.error().message().c_str());
    return 1;
  }
  const auto& h = (*reader)->header();
  std::printf("recording: %s (%zu bytes, format version %u)\n", path.c_str(), (*reader)->file_bytes(),
              record::kFormatVersion);
  std::printf("source:    %s\n", h.source.c_str());
  std::printf("created:   %lld ns since the epoch\n", static_cast<long long>(h.created_unix_ns));
  for (const auto& s : h.streams) {
    std::printf("stream %u '%s': %s %s %dx%d", s.id, s.name.c_str(), record::to_string(s.role),
                record::pixel_format_name(s.format), s.width, s.height);
    if (s.role == record::StreamRole::range) std::printf(", %.3f mm/count", static_cast<double>(s.range_unit_mm));
    if (s.intrinsics.fx > 0) {
      std::printf(", fx %.2f fy %.2f cx %.2f cy %.2f", s.intrinsics.fx, s.intrinsics.fy, s.intrinsics.cx,
                  s.intrinsics.cy);
    }
    std::printf("%s\n", s.calibration.empty() ? "" : ", calibration attached");
  }
  if (!h.config_text.empty()) std::printf("config snapshot: %zu bytes\n", h.config_text.size());
  const auto report = (*reader)->scan();
  for (const auto& [id, n] : report.per_stream) {
    const auto* s = h.find(id);
    std::printf("records of stream %u '%s': %llu\n", id, s ? s->name.c_str() : "?", static_cast<unsigned long long>(n));
  }
  const double span_s = static_cast<double>(report.last_capture_ns - report.first_capture_ns) / 1e9;
  std::printf("records: %llu, %.3f s recorded, %.1f MB of images\n",
              static_cast<unsigned long long>(report.good_records), span_s,
              static_cast<double>(report.image_bytes) / 1e6);
  switch (report.status) {
    case record::ParseStatus::end:
      std::printf("status: complete\n");
      return 0;
    case record::ParseStatus::unclosed:
    case record::ParseStatus::truncated:
      std::printf("status: %s, last good record %s\n", record::to_string(report.status), report.last_good().c_str());
      std::fprintf(stderr, "rangesift play: %s\n", report.message.c_str());
      return 3;
    default:
      std::printf("status: corrupt, last good record %s\n", report.last_good().c_str());
      std::fprintf(stderr, "rangesift play: %s\n", report.message.c_str());
      return 1;
  }
}

int replay(const std::string& path, bool fast, bool loop) {
  auto session = record::PlaybackSession::open(path, {.real_time = !fast, .loop = loop});
  if (!session) {
    std::fprintf(stderr, "rangesift play: %s\n", session.error().message().c_str());
    return 1;
  }
  std::size_t biggest = 0;
  std::vector<std::unique_ptr<record::PlaybackCamera>> cams;
  for (const auto& s : (*session)->header().streams) {
    biggest = std::max(biggest, static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) *
                                    static_cast<std::size_t>(record::pixel_bytes(s.format)));
    cams.push_back(std::make_unique<record::PlaybackCamera>(*session, s.id, s.name, s.id));
  }
  FramePool pool("play", 4, std::max<std::size_t>(biggest, 64));
  for (auto& c : cams) (void)c->start();
  // One thread takes every stream's records in file order, so the cameras are polled in turn.
  std::uint64_t frames = 0;
  const Nanos t0 = monotonic_ns();
  Nanos next_line = t0 + 1'000'000'000;
  while (!(*session)->finished()) {
    for (auto& c : cams) {
      if (auto f = c->dequeue(pool, 1'000'000)) ++frames;
    }
    if (monotonic_ns() >= next_line) {
      next_line += 1'000'000'000;
      std::fprintf(stderr, "\rplayed %llu frames in %.1f s", static_cast<unsigned long long>(frames),
                   ns_to_ms(monotonic_ns() - t0) / 1000);
    }
  }
  std::fprintf(stderr, "\rplayed %llu frames in %.2f s\n", static_cast<unsigned long long>(frames),
               ns_to_ms(monotonic_ns() - t0) / 1000);
  const std::string end = (*session)->end_message();
  if (end.find("complete") == std::string::npos) {
    std::fprintf(stderr, "rangesift play: stopped early: %s\n", end.c_str());
    return end.find("checksum") != std::string::npos || end.find("invalid") != std::string::npos ? 1 : 3;
  }
  return 0;
}

}  // namespace

void register_play(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("play", "check (--info) or replay a recording");
  struct Args {
    std::string file;
    bool fast = false, loop = false, info = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "the recording")->required();
  cmd->add_flag("--fast", a->fast, "as fast as possible instead of the recorded timing");
  cmd->add_flag("--loop", a->loop, "start over at the end (until interrupted)");
  cmd->add_flag("--info", a->info,
                "print the header and per-stream record counts; report damage with the index of the last good "
                "record (exit 1 corrupt, 3 cut short)");
  cmd->callback([a, &exit_code] { exit_code = a->info ? print_info(a->file) : replay(a->file, a->fast, a->loop); });
}

}  // namespace rangesift::tools
