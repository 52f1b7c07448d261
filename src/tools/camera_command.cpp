// `rangesift camera list`: the cameras this machine can see (V4L2 device nodes; Aravis USB3 Vision cameras; GigE
// Vision cameras only with --gige, because GigE discovery broadcasts on every network interface).
// `rangesift camera set NAME PARAM VALUE`: changes a sensor parameter of the running daemon's camera NAME
// through its control socket (protocol in drivers/camera/control_protocol.hpp); the daemon answers with the value
// read back from the camera. `rangesift camera get NAME PARAM` reads one back.
#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "camera/control_protocol.hpp"
#include "config/toml_guard.hpp"
#include "tools/commands.hpp"
#include "v4l2/v4l2_camera.hpp"
#if RANGESIFT_WITH_ARAVIS
#include "aravis/aravis_camera.hpp"
#endif

namespace rangesift::tools {
namespace {

int list_cameras(bool gige, bool fake, const std::string& dev_dir) {
  int found = 0;
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dev_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("video")) nodes.push_back(e.path().string());
  }
  std::sort(nodes.begin(), nodes.end());
  for (const auto& node : nodes) {
    auto d = camera::v4l2::describe_device(camera::v4l2::system_device_ops(), node);
    if (!d) {
      std::fprintf(stderr, "rangesift camera list: %s\n", d.error().message().c_str());
      continue;
    }
    if (!d->capture) continue;  // metadata nodes of UVC cameras
    std::string formats;
    for (auto f : d->formats) formats += (formats.empty() ? "" : ",") + camera::v4l2::fourcc_to_string(f);
    std::printf("v4l2    %-16s %-32s %s [%s]\n", node.c_str(), d->card.c_str(), d->bus.c_str(), formats.c_str());
    ++found;
  }
#if RANGESIFT_WITH_ARAVIS
  for (const auto& d : camera::aravis::list_devices(gige, /*usb3=*/true, fake)) {
    std::printf("aravis  %-32s %s %s serial %s (%s, %s)\n", d.id.c_str(), d.vendor.c_str(), d.model.c_str(),
                d.serial.c_str(), d.protocol.c_str(), d.address.c_str());
    ++found;
  }
#else
  if (gige || fake) std::fprintf(stderr, "rangesift camera list: this build has no Aravis (GenICam) support\n");
#endif
  if (found == 0) std::printf("no cameras found%s\n", gige ? "" : " (GigE Vision cameras are listed only with --gige)");
  return 0;
}

std::string socket_from_config(const std::string& path, std::string& error) {
  auto t = config::parse_toml_file(path, "config file");
  if (!t) {
    error = t.error().message();
    return {};
  }
  if (auto s = (*t)["daemon"]["status_socket"].value<std::string>()) return *s;
  return "/run/rangesift/status.sock";  // the daemon's default
}

// Sends one control request; prints the value the daemon read back. Exit 0 ok, 1 refused/unreachable, 2 usage.
int send_request(const Result<std::string>& request, const std::string& config, const std::string& socket,
                 const char* verb) {
  if (!request) {
    std::fprintf(stderr, "rangesift camera %s: %s\n", verb, request.error().message().c_str());
    return 2;
  }
  std::string path = socket;
  if (path.empty()) {
    std::string error;
    path = socket_from_config(config, error);
    if (path.empty()) {
      std::fprintf(stderr, "rangesift camera %s: %s\n", verb, error.c_str());
      return 2;
    }
  }
  auto reply = camera::control_request(path, *request);
  if (!reply) {
    std::fprintf(stderr, "rangesift camera %s: %s\n", verb, reply.error().message().c_str());
    return 1;
  }
  if (reply->starts_with("ok")) {
    std::string value = reply->substr(2);
    while (!value.empty() && (value.front() == ' ')) value.erase(0, 1);
    if (!value.empty()) std::fputs(value.c_str(), stdout);
    return 0;
  }
  std::fprintf(stderr, "rangesift camera %s: %s", verb, reply->c_str());
  if (!reply->ends_with("\n")) std::fputc('\n', stderr);
  return 1;
}

}  // namespace

void register_camera(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("camera", "list cameras; change a running camera's parameters");
  cmd->require_subcommand(1);

  struct ListArgs {
    bool gige = false;
    bool fake = false;
    std::string dev_dir = "/dev";
  };
  auto la = std::make_shared<ListArgs>();
  auto* list = cmd->add_subcommand("list", "list V4L2 and Aravis (USB3 Vision; GigE Vision with --gige) cameras");
  list->add_flag("--gige", la->gige, "also discover GigE Vision cameras (broadcasts on every network interface)");
  list->add_flag("--fake", la->fake, "also list Aravis' built-in fake camera");
  list->add_option("--dev", la->dev_dir, "where to look for video device nodes")->capture_default_str();
  list->callback([la, &exit_code] { exit_code = list_cameras(la->gige, la->fake, la->dev_dir); });

  struct SetArgs {
    std::string camera, parameter;
    double value = 0;
    std::string config = "/etc/rangesift/rangesift.toml";
    std::string socket;
  };
  auto sa = std::make_shared<SetArgs>();
  auto* set = cmd->add_subcommand("set",
                                  "set a sensor parameter (exposure_us, gain_db, integration_time_us, "
                                  "amplitude_threshold, ...) of a camera of the running daemon");
  set->add_option("NAME", sa->camera, "camera name ([[camera]] name in the config)")->required();
  set->add_option("PARAM", sa->parameter, "parameter name")->required();
  set->add_option("VALUE", sa->value, "new value")->required();
  set->add_option("-c,--config", sa->config, "the daemon's configuration (for daemon.status_socket)")
      ->capture_default_str();
  set->add_option("--socket", sa->socket, "control socket path (overrides the config)");
  set->callback([sa, &exit_code] {
    exit_code =
        send_request(camera::format_set_request(sa->camera, sa->parameter, sa->value), sa->config, sa->socket, "set");
  });

  auto ga = std::make_shared<SetArgs>();
  auto* get = cmd->add_subcommand("get", "read a sensor parameter back from a camera of the running daemon");
  get->add_option("NAME", ga->camera, "camera name ([[camera]] name in the config)")->required();
  get->add_option("PARAM", ga->parameter, "parameter name")->required();
  get->add_option("-c,--config", ga->config, "the daemon's configuration (for daemon.status_socket)")
      ->capture_default_str();
  get->add_option("--socket", ga->socket, "control socket path (overrides the config)");
  get->callback([ga, &exit_code] {
    exit_code = send_request(camera::format_get_request(ga->camera, ga->parameter), ga->config, ga->socket, "get");
  });
}

}  // namespace rangesift::tools
