// Hardware-in-the-loop camera test: every connected camera that matches a model in cameras.toml is opened,
// configured and streamed through our driver, and checked against that model's expectations. Exit codes:
// 0 all matched cameras passed, 1 a camera failed, 77 no matching camera here (CTest SKIP_RETURN_CODE).
// GigE Vision discovery broadcasts, so it runs only with RANGESIFT_HIL_GIGE=1 (on the bench's camera network).
#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "v4l2/v4l2_camera.hpp"
#if RANGESIFT_WITH_ARAVIS
#include "aravis/aravis_camera.hpp"
#endif

namespace {

using namespace rangesift;
using namespace rangesift::camera;

std::optional<PixelFormat> pixel_from(const std::string& s) {
  if (s == "bgr8") return PixelFormat::bgr8;
  if (s == "grey8") return PixelFormat::grey8;
  if (s == "range_u16") return PixelFormat::range_u16;
  return std::nullopt;
}

// Streams `frames` dequeues and counts whole frames; prints one line per camera.
bool stream_check(Camera& cam, const CameraConfig& cfg, const toml::table& model, const std::string& label) {
  const auto frames = model["frames"].value_or(30);
  const auto min_good = model["min_good"].value_or(frames);
  auto fail_with = [&](const Error& e) {
    std::printf("FAIL %s: %s\n", label.c_str(), e.message().c_str());
    return false;
  };
  if (auto st = cam.open(); !st) return fail_with(st.error());
  if (auto st = cam.configure(cfg.settings); !st) return fail_with(st.error());
  if (auto st = cam.start(); !st) return fail_with(st.error());
  const int bpp = bytes_per_pixel(cfg.settings.format);
  FramePool pool("hil", 4, static_cast<std::size_t>(4096) * 4096 * static_cast<std::size_t>(bpp));
  int good = 0;
  for (int i = 0; i < frames; ++i) {
    auto f = cam.dequeue(pool, 0);
    if (!f) continue;
    const FrameMeta& m = f->meta();
    const bool size_ok = (cfg.settings.width == 0 || m.width == cfg.settings.width) &&
                         (cfg.settings.height == 0 || m.height == cfg.settings.height);
    const bool time_ok = m.t_capture_ns <= m.t_dequeue_ns && m.t_capture_ns > m.t_dequeue_ns - 1'000'000'000;
    good += size_ok && time_ok && m.format == cfg.settings.format;
  }
  (void)cam.stop();
  const Stats s = cam.stats();
  const bool ok = good >= min_good;
  std::printf("%s %s: %d/%d good (need %d); timeouts %llu failures %llu underruns %llu\n", ok ? "PASS" : "FAIL",
              label.c_str(), good, frames, min_good, static_cast<unsigned long long>(s.timeouts),
              static_cast<unsigned long long>(s.failures), static_cast<unsigned long long>(s.underruns));
  return ok;
}

CameraConfig config_from(const toml::table& model, Driver driver, const std::string& device) {
  CameraConfig c;
  c.name = "hil";
  c.driver = driver;
  c.device = device;
  c.settings.width = model["width"].value_or(0);
  c.settings.height = model["height"].value_or(0);
  c.settings.fps = model["fps"].value_or(0.0);
  c.settings.format = pixel_from(model["pixel"].value_or(std::string("bgr8"))).value_or(PixelFormat::bgr8);
  c.role = c.settings.format == PixelFormat::range_u16 ? Role::range : Role::colour;
  if (auto pf = model["pixel_format"].value<std::string>()) c.options["pixel_format"] = *pf;
  if (const auto* opts = model["options"].as_table())
    for (const auto& [k, v] : *opts)
      if (auto s = v.value<std::string>()) c.options[std::string(k.str())] = *s;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(RANGESIFT_SOURCE_DIR) + "/tests/hil/cameras.toml";
  toml::table models;
  try {
    models = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), std::string(e.description()).c_str());
    return 1;
  }
  int tested = 0, failed = 0;

  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
    if (!e.path().filename().string().starts_with("video")) continue;
    auto d = v4l2::describe_device(v4l2::system_device_ops(), e.path().string());
    if (!d || !d->capture) continue;
    const toml::table* model = nullptr;
    if (const auto* list = models["v4l2"].as_array())
      for (const auto& m : *list)
        if (const auto* t = m.as_table();
            t && d->card.find((*t)["match"].value_or(std::string("\x01"))) != std::string::npos)
          model = t;
    if (!model) {
      std::printf("skip %s (%s): no model in %s\n", d->path.c_str(), d->card.c_str(), path.c_str());
      continue;
    }
    ++tested;
    bool ok = true;
    if (const auto* formats = (*model)["formats"].as_array())
      for (const auto& f : *formats) {
        auto cc = v4l2::fourcc_from_string(f.value_or(std::string()));
        if (!cc || std::find(d->formats.begin(), d->formats.end(), *cc) == d->formats.end()) {
          std::printf("FAIL %s: format %s not offered\n", d->card.c_str(), f.value_or(std::string("?")).c_str());
          ok = false;
        }
      }
    const auto cfg = config_from(*model, Driver::v4l2, d->path);
    v4l2::V4l2Camera cam(cfg);
    ok = stream_check(cam, cfg, *model, d->card + " (" + d->path + ")") && ok;
    failed += !ok;
  }

#if RANGESIFT_WITH_ARAVIS
  const char* gige = std::getenv("RANGESIFT_HIL_GIGE");
  for (const auto& d : aravis::list_devices(gige && std::string(gige) == "1", /*usb3=*/true, /*fake=*/false)) {
    const std::string name = d.vendor + " " + d.model;
    const toml::table* model = nullptr;
    if (const auto* list = models["aravis"].as_array())
      for (const auto& m : *list)
        if (const auto* t = m.as_table();
            t && name.find((*t)["match"].value_or(std::string("\x01"))) != std::string::npos)
          model = t;
    if (!model) {
      std::printf("skip %s (%s): no model in %s\n", d.id.c_str(), name.c_str(), path.c_str());
      continue;
    }
    ++tested;
    auto cfg = config_from(*model, Driver::aravis, d.id);
    aravis::AravisCamera cam(cfg);
    bool ok = stream_check(cam, cfg, *model, name + " (" + d.id + ")");
    if ((*model)["scan3d"].value_or(false) && cam.range_scale().unit_mm == cfg.range_unit_mm) {
      std::printf("FAIL %s: no Scan3dCoordinateScale reported\n", name.c_str());
      ok = false;
    }
    failed += !ok;
  }
#endif
  if (tested == 0) {
    std::printf("no camera matching %s is connected: skipped\n", path.c_str());
    return 77;
  }
  return failed == 0 ? 0 : 1;
}
