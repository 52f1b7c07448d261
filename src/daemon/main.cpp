// rangesiftd: the supervised real-time recognition daemon (foreground, logs to stderr; what systemd runs).
#include <CLI/CLI.hpp>
#include <string>

#include "daemon/daemon.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rangesiftd: range-enhanced SIFT recognition daemon (systemd Type=notify; logs to stderr)",
               "rangesiftd"};
  std::string config = "/etc/rangesift/rangesift.toml";
  app.add_option("-c,--config", config, "configuration file (TOML); see config/rangesift.toml")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return rangesift::daemon::run(config);
}
