#include "config/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <span>
#include <sstream>

#include "config/toml_guard.hpp"

namespace rangesift::config {
namespace {

// Collects every problem with its location; a load fails if any was found.
struct Diagnostics {
  std::string file;
  std::map<std::string, std::string> env_keys;  // key path -> environment variable that set it
  std::vector<std::string> errors;

  std::string where(const toml::node* n, const std::string& key) const {
    if (auto it = env_keys.find(key); it != env_keys.end()) return it->second + " (environment)";
    std::ostringstream s;
    s << file;
    if (n != nullptr && n->source().begin.line > 0)
      s << ':' << n->source().begin.line << ':' << n->source().begin.column;
    return s.str();
  }
  void error(const toml::node* n, const std::string& key, const std::string& what) {
    errors.push_back(where(n, key) + ": " + key + ": " + what);
  }
};

std::string show(const toml::node& n) {
  std::ostringstream s;
  if (auto* str = n.as_string()) {
    s << '"' << str->get() << '"';
  } else if (n.is_table()) {
    s << "(table)";
  } else if (n.is_array()) {
    s << "(array)";
  } else {
    n.visit([&s](auto&& v) {
      if constexpr (toml::is_value<decltype(v)>) s << v;
    });
  }
  return s.str();
}

std::string join(const std::string& a, std::string_view b) {
  return a.empty() ? std::string(b) : a + "." + std::string(b);
}

template <class T>
std::string range_text(T lo, T hi) {
  std::ostringstream s;
  s << "allowed " << lo << ".." << hi;
  return s.str();
}

// Reads the keys of one table; remembers which were read so the rest are reported as unknown.
class Reader {
 public:
  Reader(const toml::table* t, std::string path, Diagnostics& d) : t_(t), path_(std::move(path)), d_(d) {}

  [[nodiscard]] const toml::node* node(std::string_view key) {
    used_.insert(std::string(key));
    return t_ == nullptr ? nullptr : t_->get(key);
  }
  [[nodiscard]] std::string key(std::string_view k) const { return join(path_, k); }
  [[nodiscard]] const std::string& path() const { return path_; }
  Diagnostics& diag() { return d_; }

  template <class T>
  void integer(std::string_view k, T& out, long long lo, long long hi) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    auto v = n->value_exact<std::int64_t>();
    if (!v) {
      d_.error(n, key(k), show(*n) + ": expected an integer (" + range_text(lo, hi) + ")");
    } else if (*v < lo || *v > hi) {
      d_.error(n, key(k), std::to_string(*v) + ": out of range (" + range_text(lo, hi) + ")");
    } else {
      out = static_cast<T>(*v);
    }
  }
  void number(std::string_view k, double& out, double lo, double hi) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    std::optional<double> v;
    if (auto i = n->value_exact<std::int64_t>()) v = static_cast<double>(*i);
    if (auto f = n->value_exact<double>()) v = *f;
    if (!v) {
      d_.error(n, key(k), show(*n) + ": expected a number (" + range_text(lo, hi) + ")");
    } else if (!std::isfinite(*v) || *v < lo || *v > hi) {
      d_.error(n, key(k), show(*n) + ": out of range (" + range_text(lo, hi) + ")");
    } else {
      out = *v;
    }
  }
  void boolean(std::string_view k, bool& out) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    if (auto v = n->value_exact<bool>()) {
      out = *v;
    } else {
      d_.error(n, key(k), show(*n) + ": expected true or false");
    }
  }
  void string(std::string_view k, std::string& out, bool non_empty = false) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    if (auto v = n->value_exact<std::string>()) {
      if (non_empty && v->empty()) {
        d_.error(n, key(k), "\"\": must not be empty");
      } else {
        out = *v;
      }
    } else {
      d_.error(n, key(k), show(*n) + ": expected a string");
    }
  }
  template <class E>
  void choice(std::string_view k, E& out, std::initializer_list<std::pair<std::string_view, E>> options) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    std::string allowed;
    for (auto& [name, value] : options) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
    auto v = n->value_exact<std::string>();
    if (v) {
      for (auto& [name, value] : options) {
        if (*v == name) {
          out = value;
          return;
        }
      }
    }
    d_.error(n, key(k), show(*n) + ": expected one of " + allowed);
  }
  void int_list(std::string_view k, std::vector<int>& out, int lo, int hi) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    if (auto i = n->value_exact<std::int64_t>()) {  // a single CPU, or -1 = any
      if (*i == -1) {
        out.clear();
      } else if (*i < lo || *i > hi) {
        d_.error(n, key(k), std::to_string(*i) + ": out of range (-1 = any, or " + range_text(lo, hi) + ")");
      } else {
        out = {static_cast<int>(*i)};
      }
      return;
    }
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      d_.error(n, key(k), show(*n) + ": expected an integer or an array of integers");
      return;
    }
    out.clear();
    for (const toml::node& e : *a) {
      auto v = e.value_exact<std::int64_t>();
      if (!v || *v < lo || *v > hi) {
        d_.error(&e, key(k), show(e) + ": expected CPU numbers (" + range_text(lo, hi) + ")");
        return;
      }
      out.push_back(static_cast<int>(*v));
    }
  }
  void string_list(std::string_view k, std::vector<std::string>& out) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      d_.error(n, key(k), show(*n) + ": expected an array of strings");
      return;
    }
    std::vector<std::string> v;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      auto str = e.value_exact<std::string>();
      if (!str || str->empty()) {
        d_.error(&e, key(k) + "[" + std::to_string(i) + "]", show(e) + ": expected a non-empty string");
        return;
      }
      v.push_back(*str);
    }
    out = std::move(v);
  }
  // A fixed-length array of numbers (all read or none: a partial rotation would be silently wrong).
  template <std::size_t N>
  void number_array(std::string_view k, std::array<double, N>& out, double lo, double hi) {
    const toml::node* n = node(k);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != N) {
      d_.error(n, key(k), show(*n) + ": expected an array of " + std::to_string(N) + " numbers");
      return;
    }
    std::array<double, N> v{};
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node& e = *a->get(i);
      std::optional<double> x;
      if (auto iv = e.value_exact<std::int64_t>()) x = static_cast<double>(*iv);
      if (auto fv = e.value_exact<double>()) x = *fv;
      if (!x || !std::isfinite(*x) || *x < lo || *x > hi) {
        d_.error(&e, key(k) + "[" + std::to_string(i) + "]",
                 show(e) + ": expected a finite number (" + range_text(lo, hi) + ")");
        return;
      }
      v[i] = *x;
    }
    out = v;
  }
  [[nodiscard]] const toml::table* subtable(std::string_view k) {
    const toml::node* n = node(k);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) {
      d_.error(n, key(k), show(*n) + ": expected a table");
      return nullptr;
    }
    return n->as_table();
  }
  [[nodiscard]] const toml::array* array_of_tables(std::string_view k) {
    const toml::node* n = node(k);
    if (n == nullptr) return nullptr;
    const toml::array* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      d_.error(n, key(k), show(*n) + ": expected an array of tables ([[" + std::string(k) + "]])");
      return nullptr;
    }
    return a;
  }
  // Reports every key of the table that no reader asked for.
  void finish(std::string_view known_hint = {}) {
    if (t_ == nullptr) return;
    for (auto&& [k, v] : *t_) {
      if (!used_.contains(std::string(k.str()))) {
        std::string what = "unknown key";
        if (!known_hint.empty()) what += " (known: " + std::string(known_hint) + ")";
        d_.error(&v, key(k.str()), what);
      }
    }
  }

 private:
  const toml::table* t_;
  std::string path_;
  Diagnostics& d_;
  std::set<std::string> used_;
};

std::string resolve(const std::string& dir, const std::string& p) {
  if (p.empty() || p.front() == '/' || dir.empty()) return p;
  return (std::filesystem::path(dir) / p).lexically_normal().string();
}

void read_thread(Reader& parent, std::string_view name, ThreadSpec& spec, bool has_queue, int* workers) {
  const toml::table* t = parent.subtable(name);
  if (t == nullptr) return;
  Reader r(t, parent.key(name), parent.diag());
  r.int_list("cpu", spec.cpus, 0, 1023);
  r.integer("priority", spec.priority, 0, 99);
  if (has_queue) {
    r.integer("queue_depth", spec.queue_depth, 1, 4096);
    r.choice("queue_kind", spec.queue_kind, {{"lossless", QueueKind::lossless}, {"freshest", QueueKind::freshest}});
    r.integer("spin_us", spec.spin_us, 0, 10'000);
  }
  if (workers != nullptr) r.integer("workers", *workers, 1, 64);
  r.finish(has_queue ? "cpu, priority, queue_depth, queue_kind, spin_us" : "cpu, priority");
}

// Keys of a synthetic camera's params table, with their allowed range (validated here: no driver does it).
struct ParamRange {
  std::string_view name;
  double lo, hi;
};
constexpr ParamRange kSyntheticParams[] = {
    {"hfov_deg", 10, 170},      {"jitter_ms", 0, 100},        {"clock_offset_ms", -1000, 1000},
    {"noise_fraction", 0, 0.2}, {"dropout_fraction", 0, 0.9}, {"max_range_mm", 100, 60000},
    {"colour_noise", 0, 50},    {"latency_ms", 0, 1000},
};

void read_camera(const toml::table& t, std::size_t index, Config& c, Diagnostics& d) {
  Reader r(&t, "camera[" + std::to_string(index) + "]", d);
  camera::CameraConfig cam;
  r.string("name", cam.name, true);
  if (cam.name.empty()) d.error(&t, r.key("name"), "missing (every camera needs a unique name)");
  r.choice("role", cam.role, {{"colour", camera::Role::colour}, {"range", camera::Role::range}});
  r.choice("driver", cam.driver,
           {{"synthetic", camera::Driver::synthetic},
            {"playback", camera::Driver::playback},
            {"v4l2", camera::Driver::v4l2},
            {"aravis", camera::Driver::aravis}});
  r.string("device", cam.device);
  r.string("usb_id", cam.usb_id);
  auto& s = cam.settings;
  r.integer("width", s.width, 0, 16384);
  r.integer("height", s.height, 0, 16384);
  s.format = cam.role == camera::Role::range ? PixelFormat::range_u16 : PixelFormat::bgr8;
  r.choice("format", s.format,
           {{"grey8", PixelFormat::grey8},
            {"bgr8", PixelFormat::bgr8},
            {"rgb8", PixelFormat::rgb8},
            {"range_u16", PixelFormat::range_u16}});
  r.number("fps", s.fps, 0, 1000);
  r.number("exposure_us", s.exposure_us, 0, 10e6);
  r.number("gain_db", s.gain_db, -1, 100);
  r.choice("trigger", s.trigger,
           {{"free_run", camera::TriggerMode::free_run},
            {"software", camera::TriggerMode::software},
            {"hardware", camera::TriggerMode::hardware}});
  double timeout_ms = 0;
  r.number("frame_timeout_ms", timeout_ms, 0, 60000);
  s.frame_timeout_ns = static_cast<Nanos>(timeout_ms * 1e6);
  r.number("range_unit_mm", cam.range_unit_mm, 0.001, 1000);
  r.integer("range_invalid_high", cam.range_invalid_high, 1, 65535);
  if (const toml::table* p = r.subtable("params")) {
    for (auto&& [k, v] : *p) {
      const std::string_view name = k.str();  // clang 14 cannot capture a structured binding in a lambda
      const std::string key = r.key("params." + std::string(name));
      std::optional<double> val;
      if (auto i = v.value_exact<std::int64_t>()) val = static_cast<double>(*i);
      if (auto f = v.value_exact<double>()) val = *f;
      if (!val) {
        d.error(&v, key, show(v) + ": expected a number");
        continue;
      }
      if (cam.driver == camera::Driver::synthetic) {
        const auto* range = std::find_if(std::begin(kSyntheticParams), std::end(kSyntheticParams),
                                         [&](const ParamRange& pr) { return pr.name == name; });
        if (range == std::end(kSyntheticParams)) {
          std::string known;
          for (auto& pr : kSyntheticParams) known += (known.empty() ? "" : ", ") + std::string(pr.name);
          d.error(&v, key, "unknown synthetic camera parameter (known: " + known + ")");
          continue;
        }
        if (*val < range->lo || *val > range->hi) {
          d.error(&v, key, show(v) + ": out of range (" + range_text(range->lo, range->hi) + ")");
          continue;
        }
      }
      cam.params[std::string(k.str())] = *val;
    }
  }
  if (const toml::table* o = r.subtable("options")) {
    for (auto&& [k, v] : *o) {
      if (auto str = v.value_exact<std::string>()) {
        cam.options[std::string(k.str())] = *str;
      } else {
        d.error(&v, r.key("options." + std::string(k.str())), show(v) + ": expected a string");
      }
    }
  }
  if (cam.driver == camera::Driver::synthetic) {
    if (s.width == 0) s.width = cam.role == camera::Role::range ? 176 : 640;
    if (s.height == 0) s.height = cam.role == camera::Role::range ? 144 : 480;
    if (s.fps == 0) s.fps = 30;
  }
  if (cam.role == camera::Role::range && s.format != PixelFormat::range_u16) {
    d.error(r.node("format"), r.key("format"), "a range camera delivers range_u16");
  }
  if (cam.role == camera::Role::colour && s.format == PixelFormat::range_u16) {
    d.error(r.node("format"), r.key("format"), "a colour camera cannot deliver range_u16");
  }
  r.finish(
      "name, role, driver, device, usb_id, width, height, format, fps, exposure_us, gain_db, trigger, "
      "frame_timeout_ms, range_unit_mm, range_invalid_high, params, options");
  c.cameras.push_back(std::move(cam));
}

void read_scene(Reader& root, Config& c) {
  const toml::table* t = root.subtable("scene");
  if (t == nullptr) return;
  Reader r(t, "scene", root.diag());
  r.number("wall_mm", c.scene.wall_mm, 500, 60000);
  r.integer("seed", c.scene.seed, 0, 0xffffffffLL);
  if (const toml::array* a = r.array_of_tables("object")) {
    std::size_t i = 0;
    for (const toml::node& n : *a) {
      Reader o(n.as_table(), "scene.object[" + std::to_string(i++) + "]", root.diag());
      SceneObject obj;
      o.string("name", obj.name, true);
      o.string("image", obj.image, true);
      if (obj.name.empty()) root.diag().error(&n, o.key("name"), "missing");
      if (obj.image.empty()) root.diag().error(&n, o.key("image"), "missing (a binary PPM photograph)");
      obj.image = resolve(c.dir, obj.image);
      o.number("width_mm", obj.width_mm, 10, 10000);
      o.number("x", obj.x, -1, 1);
      o.number("y", obj.y, -1, 1);
      o.number("near_mm", obj.near_mm, 100, 60000);
      o.number("far_mm", obj.far_mm, 100, 60000);
      o.number("period_s", obj.period_s, 0, 3600);
      o.number("phase", obj.phase, 0, 1);
      if (obj.far_mm < obj.near_mm) {
        root.diag().error(o.node("far_mm"), o.key("far_mm"), "must be >= near_mm");
      }
      if (obj.far_mm >= c.scene.wall_mm) {
        root.diag().error(o.node("far_mm"), o.key("far_mm"), "must be in front of the wall (scene.wall_mm)");
      }
      o.finish("name, image, width_mm, x, y, near_mm, far_mm, period_s, phase");
      c.scene.objects.push_back(std::move(obj));
    }
  }
  r.finish("wall_mm, seed, object");
}

// One camera's pinhole intrinsics; `camera` is the configured camera of that role (its size must match).
void read_intrinsics(Reader& parent, std::string_view name, IntrinsicsSection& k, const camera::CameraConfig* camera) {
  const toml::table* t = parent.subtable(name);
  Diagnostics& d = parent.diag();
  if (t == nullptr) {
    d.error(parent.node(name), parent.key(name),
            "missing (mode = \"pinhole\" needs [" + parent.key(name) + "] with fx, fy, cx, cy, width, height)");
    return;
  }
  Reader r(t, parent.key(name), d);
  const std::size_t errors_before = d.errors.size();
  r.number("fx", k.fx, 0, 1e6);
  r.number("fy", k.fy, 0, 1e6);
  const bool focal_read = d.errors.size() == errors_before;  // else already reported as out of range
  r.number("cx", k.cx, -1e5, 1e5);
  r.number("cy", k.cy, -1e5, 1e5);
  r.integer("width", k.width, 1, 16384);
  r.integer("height", k.height, 1, 16384);
  for (auto [key, v] : {std::pair{"fx", k.fx}, {"fy", k.fy}}) {
    if (r.node(key) == nullptr) {
      d.error(t, r.key(key), "missing (focal length in pixels, > 0)");
    } else if (focal_read && !(v > 0)) {
      d.error(r.node(key), r.key(key), show(*r.node(key)) + ": a focal length must be > 0 (pixels)");
    }
  }
  for (const char* key : {"cx", "cy", "width", "height"}) {
    if (r.node(key) == nullptr) d.error(t, r.key(key), "missing");
  }
  // A principal point far outside the image means swapped or mistyped values (same rule as the segment library).
  if (k.width > 0 && (k.cx < -k.width || k.cx > 2.0 * k.width)) {
    d.error(r.node("cx"), r.key("cx"), show(*r.node("cx")) + ": far outside the image (allowed -width..2*width)");
  }
  if (k.height > 0 && (k.cy < -k.height || k.cy > 2.0 * k.height)) {
    d.error(r.node("cy"), r.key("cy"), show(*r.node("cy")) + ": far outside the image (allowed -height..2*height)");
  }
  if (camera != nullptr && camera->settings.width > 0 && camera->settings.height > 0 && k.width > 0 && k.height > 0 &&
      (camera->settings.width != k.width || camera->settings.height != k.height)) {
    d.error(r.node("width"), r.key("width"),
            std::to_string(k.width) + "x" + std::to_string(k.height) + ": camera \"" + camera->name + "\" delivers " +
                std::to_string(camera->settings.width) + "x" + std::to_string(camera->settings.height));
  }
  r.finish("fx, fy, cx, cy, width, height");
}

void read_calibration(Reader& root, Config& c) {
  const toml::table* t = root.subtable("calibration");
  if (t == nullptr) return;
  Diagnostics& d = root.diag();
  Reader r(t, "calibration", d);
  CalibrationSection& k = c.calibration;
  if (r.node("mode") == nullptr) d.error(t, "calibration.mode", "missing (colocated, linear or pinhole)");
  r.choice("mode", k.mode,
           {{"colocated", CalibrationMode::colocated},
            {"linear", CalibrationMode::linear},
            {"pinhole", CalibrationMode::pinhole}});
  const char* linear_keys[] = {"scale_x", "scale_y", "offset_x", "offset_y"};
  const char* pinhole_keys[] = {"range", "colour", "rotation", "translation_mm", "range_kind"};
  // Keys of the other mode are an error, not silently ignored: the user meant something by them.
  auto refuse = [&](std::span<const char* const> keys, std::string_view mode) {
    for (const char* key : keys) {
      if (const toml::node* n = r.node(key))
        d.error(n, r.key(key),
                "only with mode = \"" + std::string(mode) + "\" (mode is \"" + std::string(to_string(k.mode)) + "\")");
    }
  };
  const camera::CameraConfig* cams[2] = {nullptr, nullptr};  // range, colour
  for (const auto& cam : c.cameras) cams[cam.role == camera::Role::range ? 0 : 1] = &cam;
  switch (k.mode) {
    case CalibrationMode::colocated:
      refuse(linear_keys, "linear");
      refuse(pinhole_keys, "pinhole");
      break;
    case CalibrationMode::linear: {
      refuse(pinhole_keys, "pinhole");
      const std::size_t errors_before = d.errors.size();
      r.number("scale_x", k.scale_x, 0, 1000);
      r.number("scale_y", k.scale_y, 0, 1000);
      const bool scales_read = d.errors.size() == errors_before;
      r.number("offset_x", k.offset_x, -1e5, 1e5);
      r.number("offset_y", k.offset_y, -1e5, 1e5);
      for (auto [key, v] : {std::pair{"scale_x", k.scale_x}, {"scale_y", k.scale_y}}) {
        if (r.node(key) == nullptr) {
          d.error(t, r.key(key), "missing (colour pixels per range pixel, > 0)");
        } else if (scales_read && !(v > 0)) {
          d.error(r.node(key), r.key(key), show(*r.node(key)) + ": must be > 0 (colour pixels per range pixel)");
        }
      }
      break;
    }
    case CalibrationMode::pinhole: {
      refuse(linear_keys, "linear");
      read_intrinsics(r, "range", k.range, cams[0]);
      read_intrinsics(r, "colour", k.colour, cams[1]);
      r.number_array("rotation", k.rotation, -1.0001, 1.0001);
      r.number_array("translation_mm", k.translation_mm, -1e5, 1e5);
      bool radial = false;
      r.choice("range_kind", radial, {{"z_depth", false}, {"radial", true}});
      k.radial = radial;
      // Orthonormal with det +1 (same tolerance as the segment library): a mistyped rotation would project silently
      // wrong boxes.
      const auto& m = k.rotation;
      double orth = 0;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          double dot = 0;
          for (int x = 0; x < 3; ++x) dot += m[3 * i + x] * m[3 * j + x];
          orth = std::max(orth, std::abs(dot - (i == j ? 1.0 : 0.0)));
        }
      }
      const double det =
          m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
      if (orth > 1e-3 || std::abs(det - 1.0) > 1e-3) {
        std::ostringstream s;
        s << "not a rotation (|R*R^T - I| = " << orth << ", det = " << det << "; row-major 3x3, orthonormal, det +1)";
        d.error(r.node("rotation") != nullptr ? r.node("rotation") : t, "calibration.rotation", s.str());
      }
      break;
    }
  }
  r.finish(
      "mode; linear: scale_x, scale_y, offset_x, offset_y; pinhole: range, colour, rotation, translation_mm, "
      "range_kind");
}

void read_all(const toml::table& root_table, Config& c, Diagnostics& d) {
  Reader root(&root_table, "", d);

  if (const toml::table* t = root.subtable("daemon")) {
    Reader r(t, "daemon", d);
    r.string("status_socket", c.daemon.status_socket);
    r.integer("status_period_ms", c.daemon.status_period_ms, 50, 60000);
    r.integer("startup_timeout_ms", c.daemon.startup_timeout_ms, 100, 600000);
    r.boolean("lock_memory", c.daemon.lock_memory);
    r.integer("segment_pool", c.daemon.segment_pool, 4, 4096);
    r.integer("max_segment_px", c.daemon.max_segment_px, 0, 1 << 26);
    r.finish("status_socket, status_period_ms, startup_timeout_ms, lock_memory, segment_pool, max_segment_px");
  }
  if (!c.daemon.status_socket.empty()) c.daemon.status_socket = resolve(c.dir, c.daemon.status_socket);

  if (const toml::table* t = root.subtable("watchdog")) {
    Reader r(t, "watchdog", d);
    r.integer("period_ms", c.watchdog.period_ms, 0, 60000);
    r.integer("stall_ms", c.watchdog.stall_ms, 10, 600000);
    r.integer("limit_ms", c.watchdog.limit_ms, 10, 3600000);
    r.integer("recover_interval_ms", c.watchdog.recover_interval_ms, 10, 600000);
    if (c.watchdog.limit_ms < c.watchdog.stall_ms)
      d.error(r.node("limit_ms"), "watchdog.limit_ms", "must be >= stall_ms");
    r.finish("period_ms, stall_ms, limit_ms, recover_interval_ms");
  }

  if (const toml::array* a = root.array_of_tables("camera")) {
    std::size_t i = 0;
    for (const toml::node& n : *a) read_camera(*n.as_table(), i++, c, d);
  }
  {
    std::set<std::string> names;
    int colour = 0, range = 0;
    for (auto& cam : c.cameras) {
      if (!cam.name.empty() && !names.insert(cam.name).second) {
        d.errors.push_back(d.file + ": camera.name: \"" + cam.name + "\" used twice (names must be unique)");
      }
      (cam.role == camera::Role::colour ? colour : range)++;
    }
    if (colour != 1 || range != 1) {
      d.errors.push_back(d.file + ": camera: need exactly one colour and one range camera (found " +
                         std::to_string(colour) + " colour, " + std::to_string(range) + " range)");
    }
  }

  read_scene(root, c);

  if (const toml::table* t = root.subtable("fusion")) {
    Reader r(t, "fusion", d);
    r.number("max_gap_ms", c.fusion.max_gap_ms, 0.1, 10000);
    r.finish("max_gap_ms");
  }
  if (const toml::table* t = root.subtable("segment")) {
    Reader r(t, "segment", d);
    r.integer("bins", c.segment.bins, 1, 256);
    r.number("min_range_mm", c.segment.min_range_mm, 0, 100000);
    r.number("max_range_mm", c.segment.max_range_mm, 1, 100000);
    r.number("ignore_beyond_mm", c.segment.ignore_beyond_mm, 0, 100000);
    r.number("max_area_fraction", c.segment.max_area_fraction, 0.001, 1);
    r.integer("min_area_px", c.segment.min_area_px, 1, 1 << 24);
    r.integer("morph_open", c.segment.morph_open, 0, 15);
    r.integer("morph_close", c.segment.morph_close, 0, 15);
    r.number("merge_gap_mm", c.segment.merge_gap_mm, 0, 10000);
    if (c.segment.max_range_mm <= c.segment.min_range_mm) {
      d.error(r.node("max_range_mm"), "segment.max_range_mm", "must be > segment.min_range_mm");
    }
    r.finish(
        "bins, min_range_mm, max_range_mm, ignore_beyond_mm, max_area_fraction, min_area_px, morph_open, "
        "morph_close, merge_gap_mm");
  }
  read_calibration(root, c);
  if (const toml::table* t = root.subtable("rescale")) {
    Reader r(t, "rescale", d);
    r.boolean("enabled", c.rescale.enabled);
    r.number("reference_distance_mm", c.rescale.reference_distance_mm, 0, 100000);
    r.boolean("allow_upscale", c.rescale.allow_upscale);
    r.integer("min_side_px", c.rescale.min_side_px, 1, 4096);
    r.finish("enabled, reference_distance_mm, allow_upscale, min_side_px");
  }
  if (const toml::table* t = root.subtable("sift")) {
    Reader r(t, "sift", d);
    r.integer("first_octave", c.sift.first_octave, -1, 8);
    r.integer("octaves", c.sift.octaves, 0, 16);
    r.integer("intervals", c.sift.intervals, 1, 10);
    r.number("sigma", c.sift.sigma, 0.5, 10);
    r.number("contrast_threshold", c.sift.contrast_threshold, 0.0, 1.0);
    r.number("edge_threshold", c.sift.edge_threshold, 1.0, 100.0);
    r.integer("max_keypoints", c.sift.max_keypoints, 0, 1 << 20);
    r.finish("first_octave, octaves, intervals, sigma, contrast_threshold, edge_threshold, max_keypoints");
  }
  if (const toml::table* t = root.subtable("search")) {
    Reader r(t, "search", d);
    r.string("database", c.search.database, true);
    r.integer("cutoff", c.search.cutoff, 1, 4000);
    r.integer("min_votes", c.search.min_votes, 1, 100000);
    r.number("min_margin", c.search.min_margin, 1.0, 100.0);
    r.number("ratio", c.search.ratio, 0.0, 1.0);
    r.boolean("verify_geometry", c.search.verify_geometry);
    r.integer("min_inliers", c.search.min_inliers, 3, 100000);
    r.finish("database, cutoff, min_votes, min_margin, ratio, verify_geometry, min_inliers");
  }
  if (c.search.database.empty()) {
    d.errors.push_back(d.file + ": search.database: missing (path of the .rsdb object database)");
  }
  c.search.database = resolve(c.dir, c.search.database);

  if (const toml::table* t = root.subtable("output")) {
    Reader r(t, "output", d);
    r.choice(
        "mode", c.output.mode,
        {{"broadcast", OutputMode::broadcast}, {"multicast", OutputMode::multicast}, {"unicast", OutputMode::unicast}});
    r.string("address", c.output.address, true);
    r.integer("port", c.output.port, 1, 65535);
    r.string("interface", c.output.interface);
    r.integer("ttl", c.output.ttl, 0, 255);
    r.boolean("loopback", c.output.loopback);
    r.finish("mode, address, port, interface, ttl, loopback");
  }
  if (const toml::table* t = root.subtable("dds")) {
    Reader r(t, "dds", d);
    r.boolean("enabled", c.dds.enabled);
    r.integer("domain_id", c.dds.domain_id, 0, 232);
    r.string_list("interfaces", c.dds.interfaces);
    r.string("topic", c.dds.topic, true);
    r.string("xml", c.dds.xml);
    for (char ch : c.dds.topic) {
      // DDS topic names: letters, digits, '_' and '/' (ROS 2's "rt/" prefix and namespaces).
      if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '_' && ch != '/') {
        d.error(r.node("topic"), "dds.topic", "\"" + c.dds.topic + "\": only letters, digits, '_' and '/' allowed");
        break;
      }
    }
    r.finish("enabled, domain_id, interfaces, topic, xml");
  }
  if (const toml::table* t = root.subtable("offload")) {
    Reader r(t, "offload", d);
    r.choice("mode", c.offload.mode,
             {{"local", OffloadMode::local},
              {"remote", OffloadMode::remote},
              {"remote-search", OffloadMode::remote_search}});
    r.integer("deadline_ms", c.offload.deadline_ms, 10, 60000);
    r.integer("max_in_flight", c.offload.max_in_flight, 1, 64);
    r.finish("mode, deadline_ms, max_in_flight");
  }
  if (const toml::table* t = root.subtable("threads")) {
    Reader r(t, "threads", d);
    read_thread(r, "capture", c.threads.capture, true, nullptr);
    read_thread(r, "fusion", c.threads.fusion, true, nullptr);
    read_thread(r, "segment", c.threads.segment, true, nullptr);
    read_thread(r, "sift", c.threads.sift, true, &c.threads.sift_workers);
    read_thread(r, "search", c.threads.search, true, nullptr);
    read_thread(r, "broadcast", c.threads.broadcast, false, nullptr);
    r.finish("capture, fusion, segment, sift, search, broadcast");
  }
  root.finish(
      "daemon, watchdog, camera, scene, fusion, segment, calibration, rescale, sift, search, output, dds, offload, "
      "threads");

  bool synthetic = false;
  for (auto& cam : c.cameras) synthetic |= cam.driver == camera::Driver::synthetic;
  if (synthetic && c.scene.objects.empty()) {
    d.errors.push_back(d.file + ": scene.object: a synthetic camera needs at least one [[scene.object]]");
  }
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

// Applies RANGESIFT__A__B=value: walks/creates tables, indexes arrays by number, replaces the leaf.
void apply_env(toml::table& root, char** env, Diagnostics& d) {
  if (env == nullptr) return;
  for (char** e = env; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (!entry.starts_with(kEnvPrefix)) continue;
    const auto eq = entry.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string var(entry.substr(0, eq));
    const std::string value(entry.substr(eq + 1));
    std::vector<std::string> parts;
    std::string_view rest = entry.substr(kEnvPrefix.size(), eq - kEnvPrefix.size());
    while (!rest.empty()) {
      const auto sep = rest.find("__");
      parts.push_back(lower(rest.substr(0, sep)));
      rest = sep == std::string_view::npos ? std::string_view{} : rest.substr(sep + 2);
    }
    if (parts.empty() || std::any_of(parts.begin(), parts.end(), [](auto& p) { return p.empty(); })) {
      d.errors.push_back(var + " (environment): expected RANGESIFT__<TABLE>__<KEY>=<value>");
      continue;
    }
    // The value is TOML (12, 1.5, true, "text", [0, 1]); anything that does not parse is taken as a bare string.
    std::optional<toml::table> holder;
    try {
      const std::string doc = "v = " + value;
      if (check_toml_text(doc, var)) holder = toml::parse(doc);
    } catch (const toml::parse_error&) {
      holder.reset();
    }
    toml::node* cur = &root;
    std::string path;
    bool ok = true;
    for (std::size_t i = 0; i + 1 < parts.size() && ok; ++i) {
      if (auto* arr = cur->as_array(); arr != nullptr && is_index(parts[i])) {
        const auto idx = std::stoul(parts[i]);
        path += "[" + parts[i] + "]";
        if (idx >= arr->size()) {
          d.errors.push_back(var + " (environment): " + path + ": no such element (the file has " +
                             std::to_string(arr->size()) + ")");
          ok = false;
          break;
        }
        cur = arr->get(idx);
      } else if (auto* tab = cur->as_table()) {
        path = join(path, parts[i]);
        if (!tab->contains(parts[i])) tab->insert(parts[i], toml::table{});
        cur = tab->get(parts[i]);
      } else {
        d.errors.push_back(var + " (environment): " + path + " is not a table");
        ok = false;
      }
    }
    if (!ok) continue;
    auto* tab = cur->as_table();
    if (tab == nullptr) {
      d.errors.push_back(var + " (environment): " + path + " is not a table");
      continue;
    }
    const std::string key_path = join(path, parts.back());
    if (holder) {
      holder->get("v")->visit([&](auto&& x) { tab->insert_or_assign(parts.back(), x); });
    } else {
      tab->insert_or_assign(parts.back(), value);
    }
    d.env_keys[key_path] = var + "=" + value;
  }
}

Result<Config> finish_load(toml::table& table, const std::string& name, const std::string& dir, char** env) {
  Diagnostics d;
  d.file = name;
  apply_env(table, env, d);
  Config c;
  c.file = name;
  c.dir = dir;
  read_all(table, c, d);
  if (!d.errors.empty()) {
    std::string msg;
    for (auto& e : d.errors) msg += (msg.empty() ? "" : "\n") + e;
    return fail(Errc::bad_input, msg);
  }
  return c;
}

}  // namespace

std::string_view to_string(QueueKind k) noexcept { return k == QueueKind::lossless ? "lossless" : "freshest"; }

std::string_view to_string(CalibrationMode m) noexcept {
  switch (m) {
    case CalibrationMode::colocated:
      return "colocated";
    case CalibrationMode::linear:
      return "linear";
    case CalibrationMode::pinhole:
      return "pinhole";
  }
  return "unknown";
}

std::string_view to_string(OutputMode m) noexcept {
  switch (m) {
    case OutputMode::broadcast:
      return "broadcast";
    case OutputMode::multicast:
      return "multicast";
    case OutputMode::unicast:
      return "unicast";
  }
  return "unknown";
}

RuntimeParams runtime_params(const Config& c) noexcept {
  return RuntimeParams{c.segment.bins, c.rescale.reference_distance_mm, c.sift.octaves, c.search.cutoff,
                       c.search.min_votes};
}

Result<Config> load_text(std::string_view text, const std::string& name, const std::string& dir, char** env) {
  auto table = parse_toml_text(text, name);
  if (!table) return std::unexpected(table.error());
  return finish_load(*table, name, dir, env);
}

Result<Config> load_file(const std::string& path, char** env) {
  auto text = read_text_file(path, "config file");
  if (!text) return std::unexpected(text.error());
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return load_text(*text, path, dir.empty() ? "." : dir, env);
}

}  // namespace rangesift::config
