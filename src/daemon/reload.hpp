#pragma once
// SIGHUP: what changed in the configuration file, key by key, and where each change goes. The runtime parameters
// (bins, reference distance, octaves, cutoff, min votes) go to Pipeline::apply(); a camera's runtime-settable keys
// (exposure_us, gain_db, params."feature.<GenICam name>") go to the camera's capture thread; every other changed
// key needs a restart: it is not applied, and the report names it.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "config/config.hpp"

namespace rangesift::daemon {

class Pipeline;

// A TOML document flattened to "table.key" -> value text: "segment.bins" -> "9", "camera[0].exposure_us" -> "5000",
// "threads.capture.cpu" -> "[0]". Values compare by their text.
using FlatToml = std::map<std::string, std::string>;
Result<FlatToml> flatten_toml_file(const std::string& path);
Result<FlatToml> flatten_toml_text(std::string_view text, const std::string& name);

// The configuration file read again for a SIGHUP: validated by config::load_file (with the environment `env`) and
// flattened; either failing rejects the file, with the reason.
struct ReloadedFile {
  config::Config config;
  FlatToml flat;
};
Result<ReloadedFile> read_for_reload(const std::string& path, char** env);

struct CameraChange {
  std::string key;        // as in the file: "camera[1].params.feature.AmplitudeThreshold"
  std::string camera;     // CameraConfig::name
  std::string parameter;  // what set_parameter() takes: "exposure_us", "feature.AmplitudeThreshold"
  double value = 0;
};

struct ReloadPlan {
  std::vector<std::string> runtime;   // changed runtime-parameter keys (applied together by Pipeline::apply)
  std::vector<CameraChange> cameras;  // applied one by one on the cameras' capture threads
  std::vector<std::string> restart;   // changed keys that need a restart (not applied)
};
// `fresh` is the new file already validated by config::load_file (so its values are in range).
ReloadPlan plan_reload(const FlatToml& before, const FlatToml& after, const config::Config& fresh);

struct ReloadReport {
  std::uint64_t number = 0;          // 1 for the first SIGHUP
  std::string rejected;              // non-empty: the whole new file was rejected (message), nothing applied
  std::vector<std::string> applied;  // keys in force now
  std::vector<std::string> failed;   // "key: reason" (a camera refused it, ...)
  std::vector<std::string> restart;  // keys that need a restart
  // One line for the log and the status reply: "reload 2: applied segment.bins; needs a restart (not applied):
  // camera[0].width".
  [[nodiscard]] std::string line() const;
};

// What is in force after a reload: the new file's keys (`after`) except those `report` did not apply (restart,
// failed), which keep their `running` value, so that they are reported again by the next reload.
FlatToml in_force_after(const FlatToml& running, const FlatToml& after, const ReloadReport& report);

// Applies `plan` (runtime parameters of `fresh`, then the camera changes, each waiting up to `camera_timeout_ns`).
ReloadReport apply_reload(Pipeline& pipeline, const ReloadPlan& plan, const config::Config& fresh,
                          std::int64_t camera_timeout_ns);

}  // namespace rangesift::daemon
