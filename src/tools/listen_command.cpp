// `rangesift listen`: receives the daemon's result datagrams and prints them, one per line (text or JSON),
// with object names from the database the same config names.
#include <cstdio>
#include <optional>
#include <string>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "net/protocol.hpp"
#include "net/udp.hpp"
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

}  // namespace

void register_listen(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("listen", "print the result datagrams rangesiftd sends (text or JSON lines)");
  struct Args {
    std::string config = "/etc/rangesift/rangesift.toml";
    bool json = false;
    long count = 0;
    double seconds = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "the daemon's configuration (output destination, database)")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "one JSON object per line: sid, object, votes, range_mm, box, ...");
  cmd->add_option("--count", a->count, "exit after this many datagrams (0 = never)");
  cmd->add_option("--seconds", a->seconds, "exit after this many seconds (0 = never)");
  cmd->callback([a, &exit_code] {
    auto cfg = config::load_file(a->config, environ);
    if (!cfg) {
      std::fprintf(stderr, "rangesift listen: %s\n", cfg.error().message().c_str());
      exit_code = 2;
      return;
    }
    std::optional<db::Database> database;
    if (auto d = db::Database::open(cfg->search.database)) {
      database.emplace(std::move(*d));
    } else {
      std::fprintf(stderr, "rangesift listen: %s (printing object ids only)\n", d.error().message().c_str());
    }
    auto rx = net::Receiver::open(daemon::make_endpoint(*cfg));
    if (!rx) {
      std::fprintf(stderr, "rangesift listen: %s\n", rx.error().message().c_str());
      exit_code = 1;
      return;
    }
    const Nanos end = a->seconds > 0 ? monotonic_ns() + static_cast<Nanos>(a->seconds * 1e9) : 0;
    std::uint8_t buf[2048];
    std::string from;
    long got = 0;
    exit_code = 0;
    while ((a->count == 0 || got < a->count) && (end == 0 || monotonic_ns() < end)) {
      auto n = rx->receive(buf, 100, &from);
      if (!n) {
        std::fprintf(stderr, "rangesift listen: %s\n", n.error().message().c_str());
        exit_code = 1;
        return;
      }
      if (*n == 0) continue;
      auto d = net::decode(std::span<const std::uint8_t>(buf, *n));
      if (!d) {
        // Reported and skipped: a stray or malformed datagram never ends listening.
        std::fprintf(stderr, "rangesift listen: datagram from %s ignored: %s\n", from.c_str(),
                     d.error().message().c_str());
        continue;
      }
      ++got;
      std::string name;
      if (d->object_id >= 0) {
        name = database ? std::string(database->object_name(d->object_id)) : "";
        if (name.empty()) name = "#" + std::to_string(d->object_id);
      }
      const double latency_ms = ns_to_ms(d->t_publish_ns - d->t_capture_ns);
      if (a->json) {
        std::printf(
            "{\"seq\":%llu,\"sid\":%llu,\"frame\":%llu,\"object\":%s,\"object_id\":%d,\"votes\":%u,"
            "\"runner_up_votes\":%u,\"descriptors\":%u,\"box\":[%d,%d,%d,%d],\"range_mm\":%.1f,\"scale\":%.4f,"
            "\"t_capture_ns\":%lld,\"t_publish_ns\":%lld,\"latency_ms\":%.3f,\"flags\":%u}\n",
            static_cast<unsigned long long>(d->sequence), static_cast<unsigned long long>(d->sid),
            static_cast<unsigned long long>(d->frame_id), name.empty() ? "null" : json_string(name).c_str(),
            d->object_id, d->votes, d->runner_up_votes, d->descriptors, d->box_x, d->box_y, d->box_w, d->box_h,
            static_cast<double>(d->range_mm), static_cast<double>(d->scale), static_cast<long long>(d->t_capture_ns),
            static_cast<long long>(d->t_publish_ns), latency_ms, d->flags);
      } else {
        std::printf(
            "sid %-8llu frame %-7llu %-16s votes %3u (runner-up %3u) %5.2f m  box %d,%d %dx%d  latency %.1f ms\n",
            static_cast<unsigned long long>(d->sid), static_cast<unsigned long long>(d->frame_id),
            name.empty() ? "-" : name.c_str(), d->votes, d->runner_up_votes, static_cast<double>(d->range_mm) / 1000.0,
            d->box_x, d->box_y, d->box_w, d->box_h, latency_ms);
      }
      std::fflush(stdout);
    }
  });
}

}  // namespace rangesift::tools
