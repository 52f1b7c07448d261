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
#include "tools/result_printer.hpp"

extern char** environ;

namespace rangesift::tools {
void register_listen(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("listen", "print the result datagrams rangesiftd sends (text or JSON lines)");
  auto a = std::make_shared<ListenOptions>();
  add_listen_options(*cmd, *a, "the daemon's configuration (output destination, database)");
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
      print_result(*d, name, a->json);
      std::fflush(stdout);
    }
  });
}

}  // namespace rangesift::tools
