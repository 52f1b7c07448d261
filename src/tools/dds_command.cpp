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
#include "tools/result_printer.hpp"

extern char** environ;

namespace rangesift::tools {

void register_dds(CLI::App& app, int& exit_code) {
  auto* dds_cmd = app.add_subcommand("dds", "DDS (Cyclone DDS / ROS 2) side of the daemon (docs/dds.md)");
  dds_cmd->require_subcommand(1);
  auto* cmd = dds_cmd->add_subcommand("listen", "subscribe to the daemon's DDS results topic and print detections");
  auto a = std::make_shared<ListenOptions>();
  add_listen_options(*cmd, *a, "the daemon's configuration ([dds]: domain, interfaces, topic)");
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
        print_result(det.result, det.object_name, a->json);
        ++printed;
      }
      std::fflush(stdout);
    }
  });
}

}  // namespace rangesift::tools
