// A GigE Vision camera simulator for the daemon's functional test: Aravis' ArvGvFakeCamera (real GVCP/GVSP on
// UDP) whose frames show the synthetic scene of a rangesift config (posters textured with real photographs in
// front of a wall), rendered at fill time. `--camera colour` sends RGB8, `--camera range` sends Coord3D_C16 with
// the ToF GenICam description (tests/drivers/data/aravis-tof-camera.xml: 0.25 mm per count).
// Run it only inside a private network namespace (the functional test's wrapper does `unshare -n`).
//
//   gv_scene_camera --config demo.toml --camera range --address 127.0.0.2 --serial TOF01 --xml tof.xml
//   gv_scene_camera --write-empty-db out.rsdb
#include <arv.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "config/config.hpp"
#include "daemon/scene.hpp"
#include "db/builder.hpp"

namespace {

using namespace rangesift;

std::atomic<bool> g_stop{false};

struct Fill {
  std::shared_ptr<const daemon::Scene> scene;
  double hfov_deg = 60;
  bool range = false;
  double unit_mm = 0.25;
  std::uint32_t seed = 1;
  cv::Mat bgr;  // colour scratch, reused
};

void fill(ArvBuffer* buffer, void* user, guint32, guint32, ArvPixelFormat) {
  auto* f = static_cast<Fill*>(user);
  const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
  auto* data = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  const auto k = daemon::Intrinsics::from_hfov(w, h, f->hfov_deg);
  const Nanos t = monotonic_ns();
  if (f->range) {
    cv::Mat out(h, w, CV_16UC1, data);
    daemon::RangeRender r;
    r.unit_mm = f->unit_mm;
    f->scene->render_range(t, k, r, f->seed++, out);
  } else {
    f->bgr.create(h, w, CV_8UC3);
    f->scene->render_colour(t, k, 2.0, f->seed++, f->bgr);
    cv::Mat out(h, w, CV_8UC3, data);
    cv::cvtColor(f->bgr, out, cv::COLOR_BGR2RGB);  // the wire format is RGB8
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"GigE Vision simulator showing a rangesift synthetic scene (functional tests only)"};
  std::string config, camera = "colour", address = "127.0.0.1", serial = "GV01", xml, empty_db;
  app.add_option("--config", config, "rangesift config with [scene] and [[camera]] tables");
  app.add_option("--camera", camera, "camera name in the config (its role and params.hfov_deg are used)");
  app.add_option("--address", address, "IPv4 address to serve on (must be on lo)");
  app.add_option("--serial", serial, "serial number");
  app.add_option("--xml", xml, "GenICam description (default: Aravis' fake camera)");
  app.add_option("--write-empty-db", empty_db, "write an object database with no objects and exit");
  CLI11_PARSE(app, argc, argv);

  if (!empty_db.empty()) {
    db::DatabaseBuilder builder;
    if (auto st = builder.write(empty_db); !st) {
      std::fprintf(stderr, "gv_scene_camera: %s\n", st.error().message().c_str());
      return 1;
    }
    return 0;
  }
  auto cfg = config::load_file(config, nullptr);
  if (!cfg) {
    std::fprintf(stderr, "gv_scene_camera: %s\n", cfg.error().message().c_str());
    return 1;
  }
  Fill f;
  bool found = false;
  for (const auto& c : cfg->cameras) {
    if (c.name != camera) continue;
    found = true;
    f.range = c.role == camera::Role::range;
    if (auto it = c.params.find("hfov_deg"); it != c.params.end()) f.hfov_deg = it->second;
  }
  if (!found) {
    std::fprintf(stderr, "gv_scene_camera: %s: no [[camera]] named \"%s\"\n", config.c_str(), camera.c_str());
    return 1;
  }
  auto scene = daemon::Scene::load(cfg->scene, 0);  // t0 = 0: every simulator renders the same instant
  if (!scene) {
    std::fprintf(stderr, "gv_scene_camera: %s\n", scene.error().message().c_str());
    return 1;
  }
  f.scene = *scene;

  signal(SIGTERM, [](int) { g_stop = true; });
  signal(SIGINT, [](int) { g_stop = true; });
  auto* sim = arv_gv_fake_camera_new_full(address.c_str(), serial.c_str(), xml.empty() ? nullptr : xml.c_str());
  if (!arv_gv_fake_camera_is_running(sim)) {
    std::fprintf(stderr, "gv_scene_camera: cannot serve on %s\n", address.c_str());
    g_object_unref(sim);
    return 1;
  }
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(sim);
  if (!f.range)
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT, ARV_PIXEL_FORMAT_RGB_8_PACKED);
  arv_fake_camera_set_fill_pattern(fake, fill, &f);
  std::fprintf(stderr, "gv_scene_camera: %s camera %s serving on %s\n", f.range ? "range" : "colour", serial.c_str(),
               address.c_str());
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  g_object_unref(sim);
  return 0;
}
