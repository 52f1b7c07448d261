// How `rangesift listen` (UDP) and `rangesift dds listen` (DDS) print a result: one line of text or one JSON object,
// the same fields either way, so scripts read both alike.
#pragma once

#include <string>
#include <string_view>

#include "net/protocol.hpp"

namespace CLI {
class App;
}

namespace rangesift::tools {

// Prints one result to stdout; `object_name` empty = no object (or no database to name it).
void print_result(const net::ResultDatagram& d, std::string_view object_name, bool json);

// The options both listen verbs take.
struct ListenOptions {
  std::string config = "/etc/rangesift/rangesift.toml";
  bool json = false;
  long count = 0;
  double seconds = 0;
};
void add_listen_options(CLI::App& cmd, ListenOptions& options, const char* config_help);

}  // namespace rangesift::tools
