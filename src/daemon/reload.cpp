#include "daemon/reload.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "config/toml_guard.hpp"
#include "daemon/pipeline.hpp"

namespace rangesift::daemon {
namespace {

constexpr std::array<std::string_view, 5> kRuntimeKeys = {"segment.bins", "rescale.reference_distance_mm",
                                                          "sift.octaves", "search.cutoff", "search.min_votes"};

void flatten(const toml::table& t, const std::string& prefix, FlatToml& out);

void flatten_node(const toml::node& n, const std::string& key, FlatToml& out) {
  if (const toml::table* t = n.as_table()) {
    flatten(*t, key, out);
    return;
  }
  if (const toml::array* a = n.as_array(); a != nullptr && a->is_array_of_tables()) {
    for (std::size_t i = 0; i < a->size(); ++i) flatten(*(*a)[i].as_table(), key + "[" + std::to_string(i) + "]", out);
    return;
  }
  std::ostringstream s;
  n.visit([&s](const auto& v) { s << v; });
  out[key] = s.str();
}

void flatten(const toml::table& t, const std::string& prefix, FlatToml& out) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    flatten_node(v, key, out);
  }
}

// "camera[3].rest" -> 3 and "rest"; false for any other key.
bool camera_key(const std::string& key, std::size_t& index, std::string& rest) {
  if (!key.starts_with("camera[")) return false;
  const auto close = key.find(']');
  if (close == std::string::npos || close + 1 >= key.size() || key[close + 1] != '.') return false;
  auto [p, ec] = std::from_chars(key.data() + 7, key.data() + close, index);
  if (ec != std::errc() || p != key.data() + close) return false;
  rest = key.substr(close + 2);
  return true;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

Result<FlatToml> flatten_toml_text(std::string_view text, const std::string& name) {
  auto t = config::parse_toml_text(text, name);
  if (!t) return std::unexpected(t.error());
  FlatToml out;
  flatten(*t, "", out);
  return out;
}

Result<FlatToml> flatten_toml_file(const std::string& path) {
  auto text = config::read_text_file(path, "config file");
  if (!text) return std::unexpected(text.error());
  return flatten_toml_text(*text, path);
}

ReloadPlan plan_reload(const FlatToml& before, const FlatToml& after, const config::Config& fresh) {
  std::set<std::string> keys;
  for (const auto& [k, v] : before) keys.insert(k);
  for (const auto& [k, v] : after) keys.insert(k);
  ReloadPlan plan;
  for (const auto& key : keys) {
    const auto b = before.find(key);
    const auto a = after.find(key);
    const bool removed = a == after.end();
    if (!removed && b != before.end() && b->second == a->second) continue;
    if (std::find(kRuntimeKeys.begin(), kRuntimeKeys.end(), key) != kRuntimeKeys.end()) {
      plan.runtime.push_back(key);
      continue;
    }
    std::size_t index = 0;
    std::string rest;
    // A camera key that can be set on a running camera, on a camera that is still the same one (same name).
    const auto same_camera = [&](std::size_t i) {
      const std::string name_key = "camera[" + std::to_string(i) + "].name";
      const auto nb = before.find(name_key);
      const auto na = after.find(name_key);
      return nb != before.end() && na != after.end() && nb->second == na->second;
    };
    if (!removed && camera_key(key, index, rest) && index < fresh.cameras.size() && same_camera(index)) {
      const camera::CameraConfig& cc = fresh.cameras[index];
      std::optional<CameraChange> change;
      if (rest == "exposure_us" && cc.settings.exposure_us > 0) {
        change = CameraChange{key, cc.name, "exposure_us", cc.settings.exposure_us};
      } else if (rest == "gain_db" && cc.settings.gain_db >= 0) {
        change = CameraChange{key, cc.name, "gain_db", cc.settings.gain_db};
      } else if (rest.starts_with("params.feature.")) {
        const std::string p = rest.substr(7);  // "feature.<Name>"
        if (auto it = cc.params.find(p); it != cc.params.end()) change = CameraChange{key, cc.name, p, it->second};
      }
      if (change) {
        plan.cameras.push_back(std::move(*change));
        continue;
      }
    }
    plan.restart.push_back(key);
  }
  return plan;
}

std::string ReloadReport::line() const {
  std::string s = "reload " + std::to_string(number) + ": ";
  if (!rejected.empty()) return s + "new configuration rejected, the running one stays in force: " + rejected;
  if (applied.empty() && failed.empty() && restart.empty()) return s + "no changes";
  std::vector<std::string> parts;
  if (!applied.empty()) parts.push_back("applied " + join(applied));
  if (!failed.empty()) parts.push_back("NOT applied (refused) " + join(failed));
  if (!restart.empty()) parts.push_back("needs a restart (not applied): " + join(restart));
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : "; ") + part;
  return s + out;
}

Result<ReloadedFile> read_for_reload(const std::string& path, char** env) {
  auto config = config::load_file(path, env);
  if (!config) return std::unexpected(config.error());
  auto flat = flatten_toml_file(path);
  if (!flat) return std::unexpected(flat.error());
  return ReloadedFile{std::move(*config), std::move(*flat)};
}

FlatToml in_force_after(const FlatToml& running, const FlatToml& after, const ReloadReport& report) {
  FlatToml in_force = after;
  auto keep_old = [&](const std::string& key) {
    if (auto it = running.find(key); it != running.end())
      in_force[key] = it->second;
    else
      in_force.erase(key);
  };
  for (const auto& k : report.restart) keep_old(k);
  for (const auto& f : report.failed) keep_old(f.substr(0, f.find(':')));
  return in_force;
}

ReloadReport apply_reload(Pipeline& pipeline, const ReloadPlan& plan, const config::Config& fresh,
                          std::int64_t camera_timeout_ns) {
  ReloadReport r;
  // insert, not operator=: GCC 12 -O3 on aarch64 sees a null dereference in the (empty) old elements' destruction.
  r.restart.insert(r.restart.end(), plan.restart.begin(), plan.restart.end());
  if (!plan.runtime.empty()) {
    if (auto st = pipeline.apply(config::runtime_params(fresh)); st) {
      r.applied.insert(r.applied.end(), plan.runtime.begin(), plan.runtime.end());
    } else {
      for (const auto& k : plan.runtime) r.failed.push_back(k + ": " + st.error().message());
    }
  }
  for (const CameraChange& c : plan.cameras) {
    auto v = pipeline.camera_request(c.camera, CameraMailbox::Op::set, c.parameter, c.value, camera_timeout_ns);
    if (v)
      r.applied.push_back(c.key);
    else
      r.failed.push_back(c.key + ": " + v.error().message());
  }
  return r;
}

}  // namespace rangesift::daemon
