// `rangesift dds listen`: subscribes to the daemon's DDS results topic (the [dds] section of its configuration)
// and prints each detection, one per line (text or JSON), like `rangesift listen` does for the UDP datagrams.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "dds/detections.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {
namespace {

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) out += ch;
  }
  return out + "\"";
}

void print(const dds::Detection& det, bool json) {
  const net::ResultDatagram& d = det.result;
  const double latency_ms = ns_to_ms(d.t_publish_ns - d.t_capture_ns);
  if (json) {
    std::printf(
        "{\"seq\":%llu,\"sid\":%llu,\"frame\":%llu,\"object\":%s,\"object_id\":%d,\"votes\":%u,"
        "\"runner_up_votes\":%u,\"descriptors\":%u,\"box\":[%d,%d,%d,%d],\"range_mm\":%.1f,\"scale\":%.4f,"
        "\"t_capture_ns\":%lld,\"t_publish_ns\":%lld,\"latency_ms\":%.3f,\"flags\":%u}\n",
        static_cast<unsigned long long>(d.sequence), static_cast<unsigned long long>(d.sid),
        static_cast<unsigned long long>(d.frame_id),
        det.object_name.empty() ? "null" : json_string(det.object_name).c_str(), d.object_id, d.votes,
        d.runner_up_votes, d.descriptors, d.box_x, d.box_y, d.box_w, d.box_h, static_cast<double>(d.range_mm),
        static_cast<double>(d.scale), static_cast<long long>(d.t_capture_ns), static_cast<long long>(d.t_publish_ns),
        latency_ms, d.flags);
  } else {
    std::printf("sid %-8llu frame %-7llu %-16s votes %3u (runner-up %3u) %5.2f m  box %d,%d %dx%d  latency %.1f ms\n",
                static_cast<unsigned long long>(d.sid), static_cast<unsigned long long>(d.frame_id),
                det.object_name.empty() ? "-" : det.object_name.c_str(), d.votes, d.runner_up_votes,
                static_cast<double>(d.range_mm) / 1000.0, d.box_x, d.box_y, d.box_w, d.box_h, latency_ms);
  }
}

}  // namespace

void register_dds(CLI::App& app, int& exit_code) {
  auto* dds_cmd = app.add_subcommand("dds", "DDS (Cyclone DDS / ROS 2) side of the daemon (docs/dds.md)");
  dds_cmd->require_subcommand(1);
  auto* cmd = dds_cmd->add_subcommand("listen", "subscribe to the daemon's DDS results topic and print detections");
  struct Args {
    std::string config = "/etc/rangesift/rangesift.toml";
    bool json = false;
    long count = 0;
    double seconds = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "the daemon's configuration ([dds]: domain, interfaces, topic)")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "one JSON object per line (the fields of `rangesift listen --json`)");
  cmd->add_option("--count", a->count, "exit after this many detections (0 = never)");
  cmd->add_option("--seconds", a->seconds, "exit after this many seconds (0 = never)");
  cmd->callback([a, &exit_code] {
    auto cfg = config::load_file(a->config, environ);
    if (!cfg) {
      std::fprintf(stderr, "rangesift dds listen: %s\n", cfg.error().message().c_str());
      exit_code = 2;
      return;
    }
    // Listening does not need the daemon's dds.enabled: the section says where to look.
    auto participant = dds::Participant::open(cfg->dds);
    if (!participant) {
      std::fprintf(stderr, "rangesift dds listen: %s\n", participant.error().message().c_str());
      exit_code = 1;
      return;
    }
    auto reader = dds::DetectionReader::open(std::move(*participant), cfg->dds.topic);
    if (!reader) {
      std::fprintf(stderr, "rangesift dds listen: %s\n", reader.error().message().c_str());
      exit_code = 1;
      return;
    }
    const Nanos end = a->seconds > 0 ? monotonic_ns() + static_cast<Nanos>(a->seconds * 1e9) : 0;
    std::vector<dds::Detection> got;
    long printed = 0;
    exit_code = 0;
    while ((a->count == 0 || printed < a->count) && (end == 0 || monotonic_ns() < end)) {
      if (auto st = reader->take(got, 100'000'000); !st) {
        std::fprintf(stderr, "rangesift dds listen: %s\n", st.error().message().c_str());
        exit_code = 1;
        return;
      }
      for (const auto& det : got) {
        if (a->count != 0 && printed >= a->count) break;
        print(det, a->json);
        ++printed;
      }
      std::fflush(stdout);
    }
  });
}

}  // namespace rangesift::tools
