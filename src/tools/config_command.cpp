// `rangesift config check FILE`: validates a configuration exactly as rangesiftd would (environment overrides
// included) and prints every problem with file, line, key, value and the allowed range.
#include <cstdio>
#include <string>

#include "config/config.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {

void register_config(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("config", "configuration files");
  cmd->require_subcommand(1);
  auto* check = cmd->add_subcommand("check", "validate a rangesiftd configuration file (with RANGESIFT__* overrides)");
  auto file = std::make_shared<std::string>();
  check->add_option("FILE", *file, "TOML configuration file")->required();
  check->callback([file, &exit_code] {
    auto cfg = config::load_file(*file, environ);
    if (!cfg) {
      std::fprintf(stderr, "%s\n", cfg.error().message().c_str());
      exit_code = 2;
      return;
    }
    std::printf("%s: ok (%zu cameras, %zu scene objects, %d SIFT workers, database %s, output %s %s:%d)\n", file->c_str(),
                cfg->cameras.size(), cfg->scene.objects.size(), cfg->threads.sift_workers, cfg->search.database.c_str(),
                std::string(config::to_string(cfg->output.mode)).c_str(), cfg->output.address.c_str(), cfg->output.port);
    exit_code = 0;
  });
}

}  // namespace rangesift::tools
