#include "tools/result_printer.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "base/clock.hpp"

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

void print_result(const net::ResultDatagram& d, std::string_view object_name, bool json) {
  const std::string name(object_name);
  const double latency_ms = ns_to_ms(d.t_publish_ns - d.t_capture_ns);
  if (json) {
    std::printf(
        "{\"seq\":%llu,\"sid\":%llu,\"frame\":%llu,\"object\":%s,\"object_id\":%d,\"votes\":%u,"
        "\"runner_up_votes\":%u,\"descriptors\":%u,\"box\":[%d,%d,%d,%d],\"range_mm\":%.1f,\"scale\":%.4f,"
        "\"t_capture_ns\":%lld,\"t_publish_ns\":%lld,\"latency_ms\":%.3f,\"flags\":%u}\n",
        static_cast<unsigned long long>(d.sequence), static_cast<unsigned long long>(d.sid),
        static_cast<unsigned long long>(d.frame_id), name.empty() ? "null" : json_string(name).c_str(), d.object_id,
        d.votes, d.runner_up_votes, d.descriptors, d.box_x, d.box_y, d.box_w, d.box_h, static_cast<double>(d.range_mm),
        static_cast<double>(d.scale), static_cast<long long>(d.t_capture_ns), static_cast<long long>(d.t_publish_ns),
        latency_ms, d.flags);
  } else {
    std::printf("sid %-8llu frame %-7llu %-16s votes %3u (runner-up %3u) %5.2f m  box %d,%d %dx%d  latency %.1f ms\n",
                static_cast<unsigned long long>(d.sid), static_cast<unsigned long long>(d.frame_id),
                name.empty() ? "-" : name.c_str(), d.votes, d.runner_up_votes, static_cast<double>(d.range_mm) / 1000.0,
                d.box_x, d.box_y, d.box_w, d.box_h, latency_ms);
  }
}

void add_listen_options(CLI::App& cmd, ListenOptions& options, const char* config_help) {
  cmd.add_option("-c,--config", options.config, config_help)->capture_default_str();
  cmd.add_flag("--json", options.json,
               "one JSON object per line: seq, sid, frame, object, object_id, votes, runner_up_votes, descriptors, "
               "box, range_mm, scale, t_capture_ns, t_publish_ns, latency_ms, flags");
  cmd.add_option("--count", options.count, "exit after this many results (0 = never)");
  cmd.add_option("--seconds", options.seconds, "exit after this many seconds (0 = never)");
}

}  // namespace rangesift::tools
