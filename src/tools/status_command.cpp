// `rangesift status`: the running daemon's live per-stage table, over its unix status socket.
#include <cstdio>
#include <string>

#include "config/config.hpp"
#include "daemon/status_server.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {

void register_status(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("status", "print the running rangesiftd's per-stage table (fps, work time, drops, queues)");
  struct Args {
    std::string config = "/etc/rangesift/rangesift.toml";
    std::string socket;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "the daemon's configuration (for daemon.status_socket)")->capture_default_str();
  cmd->add_option("--socket", a->socket, "status socket path (overrides the config)");
  cmd->add_flag("--json", a->json, "one JSON object instead of the table");
  cmd->callback([a, &exit_code] {
    std::string path = a->socket;
    if (path.empty()) {
      auto cfg = config::load_file(a->config, environ);
      if (!cfg) {
        std::fprintf(stderr, "rangesift status: %s\n", cfg.error().message().c_str());
        exit_code = 2;
        return;
      }
      path = cfg->daemon.status_socket;
    }
    auto reply = daemon::status_request(path, a->json ? "json" : "status");
    if (!reply) {
      std::fprintf(stderr, "rangesift status: %s\n", reply.error().message().c_str());
      exit_code = 1;
      return;
    }
    std::fputs(reply->c_str(), stdout);
    exit_code = reply->starts_with("error:") ? 1 : 0;
  });
}

}  // namespace rangesift::tools
